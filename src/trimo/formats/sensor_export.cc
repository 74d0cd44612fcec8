#include "trimo/formats/sensor_export.h"

#include <fmt/format.h>

#include <algorithm>
#include <system_error>
#include <vector>

#include "trimo/formats/body_csv.h"
#include "trimo/formats/k4abt_json.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording_clocks.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/atomic_file.h"

namespace trimo {

std::pair<std::filesystem::path, std::string> FormatSensorStream(
    SensorStreamFormat format, uint32_t sensor_id,
    const std::vector<BodyFrame>& frames, const std::filesystem::path& dir,
    const PinholeCamera& depth_camera) {
  switch (format) {
    case SensorStreamFormat::kK4abtJson:
      return {dir / fmt::format("sensor{}.json", sensor_id),
              FormatK4abtJson(frames, fmt::format("sensor{}.mkv", sensor_id))};
    case SensorStreamFormat::kNtuSkeleton:
      return {dir / fmt::format("sensor{}.skeleton", sensor_id),
              FormatNtuSkeleton(frames, depth_camera)};
    case SensorStreamFormat::kCsv:
      break;
  }
  return {dir / fmt::format("sensor{}.csv", sensor_id), FormatBodyCsv(frames)};
}

StatusOr<std::map<uint32_t, std::filesystem::path>> WriteSensorStreams(
    const RecordingContents& recording, SensorStreamFormat format,
    const std::filesystem::path& dir, const SensorStreamExport& options) {
  RecordingClocks clocks;
  std::map<uint32_t, std::vector<BodyFrame>> frames;
  for (const wire::RecordEntry& e : recording.entries) {
    clocks.Add(e);
    if (!e.has_message() || !e.message().has_body_frame()) continue;
    auto f = FromWire(e.message().body_frame());
    if (!f.ok()) continue;  // as fusion skips it
    frames[f->sensor_id.value].push_back(std::move(*f));
  }
  if (frames.empty())
    return FailedPreconditionError("the recording has no body frames");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return UnavailableError("cannot create " + dir.string() + ": " +
                            ec.message());
  // Azure Kinect device time never goes below 0: every sensor's stamps
  // (the same for all, so that a shared clock stays shared) move up by
  // whole seconds until none is.
  int64_t lowest = 0;
  for (auto& [id, list] : frames) {
    for (BodyFrame& f : list) {
      if (options.recording_time)
        f.t_client_ns = clocks.ToRecordingTime(id, f.t_client_ns);
      lowest = std::min(lowest, f.t_client_ns);
    }
  }
  const int64_t device_base_ns =
      format == SensorStreamFormat::kK4abtJson && lowest < 0
          ? (-lowest / 1'000'000'000 + 1) * 1'000'000'000
          : 0;
  std::map<uint32_t, std::filesystem::path> written;
  for (auto& [id, list] : frames) {
    // In capture order: a server records in arrival order.
    std::stable_sort(list.begin(), list.end(),
                     [](const BodyFrame& a, const BodyFrame& b) {
                       return a.t_client_ns < b.t_client_ns;
                     });
    for (BodyFrame& f : list) f.t_client_ns += device_base_ns;
    const auto [path, text] = FormatSensorStream(format, id, list, dir);
    TRIMO_RETURN_IF_ERROR(WriteFileAtomically(path, text));
    written[id] = path;
  }
  return written;
}

}  // namespace trimo
