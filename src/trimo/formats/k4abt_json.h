#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "trimo/formats/sensor_track.h"
#include "trimo/util/status.h"

namespace trimo {

// The JSON the Azure Kinect Body Tracking SDK's offline processor writes
// (and Orbbec's K4A wrapper the same way): an object with `frames`,
// `joint_names`, `bone_list`, `k4abt_sdk_version`, `source_file`; each
// frame `frame_id`, `timestamp_usec` (device time), `num_bodies`,
// `bodies`; each body `body_id`, `joint_positions` (32 [x, y, z] in mm,
// depth camera space) and `joint_orientations` (32 [w, x, y, z]), and,
// where a writer adds them, `joint_confidence_levels` (32 of 0..3).
//
// The joints are mapped to Kinect v2's 25 (by `joint_names` where the file
// has them), positions to Kinect v2 camera space in metres, confidence
// levels to tracking states (every joint Tracked where a body has no
// levels: the offline processor writes none). Frames are stamped with
// their device time. Errors name the file and the frame: not this format,
// cut or malformed JSON, a joint count other than 32, a position that is
// not a number or not in millimetres, a clock that does not rise.
StatusOr<SensorTrack> ParseK4abtJson(std::string_view text,
                                     const std::string& name,
                                     SensorId sensor_id);
StatusOr<SensorTrack> ReadK4abtJson(const std::filesystem::path& path,
                                    SensorId sensor_id);

// One sensor's frames as that JSON, for tests and for tools that read the
// format: `source_file` names the device's recording. The joints K4ABT has
// and Kinect v2 has not are made from their neighbours (each clavicle half
// way from SPINE_CHEST to its shoulder; the nose, eyes and ears at the
// head), with the confidence level of the joints they are made from.
// Orientations are written as the identity; time stamps as device time in
// microseconds, so a frame's stamp is rounded to the microsecond.
std::string FormatK4abtJson(const std::vector<BodyFrame>& frames,
                            const std::string& source_file);

}  // namespace trimo
