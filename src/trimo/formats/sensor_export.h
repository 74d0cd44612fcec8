#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "trimo/formats/recording.h"
#include "trimo/geometry/camera.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// The formats a recording's per-sensor body frames are written in: what
// the body trackers' own tools write, so that `trimo import` meets files
// it did not write by hand.
enum class SensorStreamFormat { kK4abtJson, kNtuSkeleton, kCsv };

struct SensorStreamExport {
  // Stamps on the recording's one time base (as hardware-synchronised
  // devices share one clock) instead of each sensor's own.
  bool recording_time = false;
};

// One sensor's frames in `format`: the file's name in `dir`
// (sensor<N>.json, .skeleton, .csv) and its text. NTU's depth pixels come
// from `depth_camera`.
std::pair<std::filesystem::path, std::string> FormatSensorStream(
    SensorStreamFormat format, uint32_t sensor_id,
    const std::vector<BodyFrame>& frames, const std::filesystem::path& dir,
    const PinholeCamera& depth_camera = {});

// Writes one file per sensor of the recording into `dir` (created if
// missing): sensor<N>.json, sensor<N>.skeleton or sensor<N>.csv. NTU files
// have no time stamps: their frames are the sensor's in order. Azure
// Kinect device time is never negative: where a stamp would be, every
// sensor's move up by the same whole seconds. Returns the
// files written by sensor id; fails if the recording has no body frames.
StatusOr<std::map<uint32_t, std::filesystem::path>> WriteSensorStreams(
    const RecordingContents& recording, SensorStreamFormat format,
    const std::filesystem::path& dir, const SensorStreamExport& options);

}  // namespace trimo
