#pragma once

#include <cstdint>
#include <map>
#include <optional>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/sync/clock_sync.h"

namespace trimo {

// How each sensor's time stamps in a recording map to the recording's one
// time base (server time): by the clock exchanges a server recorded, by the
// offset `trimo import` found, or by a simulator's clocks. A sensor with
// none of them keeps its own clock.
class RecordingClocks {
 public:
  // Takes what a record says about a clock; other records are ignored.
  void Add(const wire::RecordEntry& entry);

  // The recording's time of `sensor_id`'s time stamp `t_client_ns`.
  int64_t ToRecordingTime(uint32_t sensor_id, int64_t t_client_ns) const;

 private:
  struct Clock {
    ClockSync sync;
    bool has_sync = false;
    std::optional<int64_t> import_offset_ns;
    std::optional<wire::SensorTruth> simulated;
  };
  std::map<uint32_t, Clock> clocks_;
};

}  // namespace trimo
