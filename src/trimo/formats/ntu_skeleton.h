#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "trimo/formats/text_file.h"
#include "trimo/geometry/camera.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// NTU RGB+D records every Kinect v2 at 30 Hz.
inline constexpr double kNtuFrameRateHz = 30.0;

// What the name SsssCcccPpppRrrrAaaa.skeleton says, where it says it.
struct NtuFileName {
  int setup = 0, camera = 0, performer = 0, replication = 0, action = 0;
};
bool ParseNtuFileName(const std::string& file_name, NtuFileName* out);

// An NTU RGB+D .skeleton file as body frames of one sensor. Frame k is
// stamped k / 30 s in the sensor's clock (the files carry no time stamps).
// Joint positions are the file's camera-space x, y, z (metres), states its
// tracking states. Empty frames (no body) are kept as frames with no bodies.
struct NtuRecording {
  std::vector<BodyFrame> frames;
  uint32_t max_bodies = 0;
};

StatusOr<NtuRecording> ParseNtuSkeleton(const TextFile& file,
                                        SensorId sensor_id);
// Reads `path`; the sensor id is the camera number of an NTU file name
// (C001 -> 1), else `fallback_sensor_id`.
StatusOr<NtuRecording> ReadNtuSkeleton(const std::filesystem::path& path,
                                       SensorId fallback_sensor_id = {1});

// The NTU RGB+D text of one sensor's frames, in capture order: what a real
// Kinect v2 recording of the dataset looks like, for tests and for tools
// that read the dataset. Missing sequence numbers (dropped frames) are
// written as frames with no body, as the dataset's 30 Hz rows have no
// gaps. Depth pixels come from `depth_camera`; trimo has no colour camera
// or joint orientations, so colour pixels and orientations are written as
// 0, and the per-body fields (clipped edges, hand states, lean) as 0 but
// the body's tracking state (2). Coordinates are written in the shortest
// form that reads back to the same double.
std::string FormatNtuSkeleton(const std::vector<BodyFrame>& frames,
                              const PinholeCamera& depth_camera = {});
Status WriteNtuSkeleton(const std::filesystem::path& path,
                        const std::vector<BodyFrame>& frames,
                        const PinholeCamera& depth_camera = {});

}  // namespace trimo
