#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "trimo/util/status.h"

namespace trimo {

// What `trimo info` says about a file, whatever kind it is.
struct FileInfo {
  struct Sensor {
    uint32_t id = 0;
    uint64_t frames = 0;
    uint64_t depth_frames = 0;
    // Recordings: what the sensor said it is, and how its clock maps to
    // the recording's: "simulated" (the simulator's offset, t_client =
    // offset + t_true), or an import's "reference", "shared" or "motion"
    // (t = t_client + offset) with the file it came from.
    std::string model;
    std::string clock;
    std::optional<double> clock_offset_s, clock_uncertainty_s;
    std::string source_file, source_format;
  };
  std::string path;
  // "recording", "bvh", "asf_amc", "ntu_skeleton", "trc", "c3d"
  std::string kind;
  uint64_t frames = 0;
  double duration_s = 0;
  double rate_hz = 0;
  uint32_t bodies = 0;  // most people in one frame
  std::vector<Sensor> sensors;
  uint32_t joints = 0;   // of the file's own skeleton
  uint32_t markers = 0;  // TRC, C3D
  std::string mapping;   // Kinect mapping profile of a mocap file
  double height_m = 0;   // head-to-foot of the first frame, mocap files
  std::string units;
  std::map<std::string, uint64_t> messages;  // recordings: count by kind
  std::string tail_problem;                  // recordings: cut tail
  // Recordings: the frame the poses are in (RecordingSummary's).
  std::string world_frame, world_frame_description;
  bool has_ground_truth = false;
  uint64_t ground_truth_frames = 0;
  uint64_t body_frames_with_truth = 0;  // a live simulated session's
};

// Reads `path` and describes it. The kind comes from the file's content
// (a recording's magic, a C3D header) or its extension (.bvh, .amc, .asf,
// .skeleton, .trc, .c3d); an unknown kind or an unreadable file is an error
// naming it.
StatusOr<FileInfo> DescribeFile(const std::filesystem::path& path);

}  // namespace trimo
