#include "trimo/formats/recording_clocks.h"

#include "trimo/protocol/convert.h"

namespace trimo {

void RecordingClocks::Add(const wire::RecordEntry& entry) {
  if (entry.has_sensor_truth()) {
    clocks_[entry.sensor_truth().sensor_id()].simulated = entry.sensor_truth();
  } else if (entry.has_sensor_clock()) {
    clocks_[entry.sensor_clock().sensor_id()].import_offset_ns =
        entry.sensor_clock().offset_ns();
  } else if (entry.has_message() && entry.message().has_time_sync_reply()) {
    // The reply's sender is the record's sensor; T4 is its arrival.
    const wire::TimeSyncReply& r = entry.message().time_sync_reply();
    Clock& c = clocks_[entry.sensor_id()];
    c.sync.Add({r.t1_server_ns(), r.t2_client_ns(), r.t3_client_ns(),
                entry.t_server_ns()});
    c.has_sync = true;
  }
}

int64_t RecordingClocks::ToRecordingTime(uint32_t sensor_id,
                                         int64_t t_client_ns) const {
  auto it = clocks_.find(sensor_id);
  if (it == clocks_.end()) return t_client_ns;
  const Clock& c = it->second;
  if (c.has_sync) return c.sync.ClientToServer(t_client_ns);
  if (c.import_offset_ns) return t_client_ns + *c.import_offset_ns;
  if (c.simulated) return TrueTimeOfSimulatedStamp(*c.simulated, t_client_ns);
  return t_client_ns;
}

}  // namespace trimo
