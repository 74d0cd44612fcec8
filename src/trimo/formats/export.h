#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "trimo/formats/recording.h"
#include "trimo/kinematics/inverse_kinematics.h"
#include "trimo/skeleton/joints.h"
#include "trimo/util/status.h"

namespace trimo {

// Fused skeletons as the exports take them.
struct ExportJoint {
  bool valid = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, metres
  int views = 0;
  double sigma_m = 0;
};
struct ExportPerson {
  uint64_t id = 0;
  JointArray<ExportJoint> joints{};
};
struct ExportFrame {
  double t_s = 0;  // server time, seconds
  std::vector<ExportPerson> people;
};

// The fused frames of a recording (of one method, or any if empty), in
// time order. No fused frames is an error that says what to do.
StatusOr<std::vector<ExportFrame>> FusedFramesOf(
    const RecordingContents& recording, const std::string& method = "");

// One person's joints on a uniform time grid, for formats that need one
// (TRC, BVH): each grid time takes the person's nearest frame within half
// a period; a joint missing there is missing.
struct UniformTrack {
  double rate_hz = 30;
  double t0_s = 0;
  uint64_t person_id = 0;
  std::vector<JointArray<std::optional<Eigen::Vector3d>>> frames;
  // Per frame and joint, where the joint is present: its fused sigma and
  // how many views it had.
  std::vector<JointArray<double>> sigma_m;
  std::vector<JointArray<int>> views;
};
// `person_id` 0: in each frame the person with most valid joints (one
// subject, whose id may change where tracking was lost).
StatusOr<UniformTrack> ResampleTrack(const std::vector<ExportFrame>& frames,
                                     double rate_hz, uint64_t person_id = 0);

// OpenSim's TRC: the header lines, marker names (the Kinect joint names),
// Frame# and Time columns, X/Y/Z per marker in millimetres, tab-separated;
// a missing joint leaves its three cells empty.
Status WriteTrc(const UniformTrack& track, const std::filesystem::path& path);
// One row per frame, person and joint: t_s, person, joint, x_m, y_m, z_m,
// valid, views, sigma_m.
Status WriteCsv(const std::vector<ExportFrame>& frames,
                const std::filesystem::path& path);
// {"joints": [names], "frames": [{"t_s", "people": [{"id", "joints":
// [{"position": [x, y, z], "views", "sigma_m"} or null]}]}]}
Status WriteJson(const std::vector<ExportFrame>& frames,
                 const std::filesystem::path& path);
// A BVH of the Kinect hierarchy: offsets from the person's median bone
// lengths along a T-pose (y up, facing +z), the root's position and
// orientation (from the hips and the spine) and per joint the rotation
// that turns its bone from the T-pose onto the fused direction (frames
// missing a joint keep its last rotation). Rotations ZXY, degrees; metres.
Status WriteBvh(const UniformTrack& track, const std::filesystem::path& path);

// The track as the kinematics takes it: per frame its time from the
// track's start (as the TRC's Time column) and its joints.
void SkeletonSamplesOf(const UniformTrack& track, std::vector<double>* t_s,
                       std::vector<SkeletonSample>* frames);

// OpenSim's motion file of joint angles: a name line, version=1,
// nRows, nColumns (time included), inDegrees=yes, endheader; then the
// column labels (time and the coordinate names of body_model.h, OpenSim's)
// and one tab-separated row per solved frame, angles in degrees, the
// pelvis's position in metres.
Status WriteMot(const CoordinateTrack& track,
                const std::filesystem::path& path);
// The same columns as CSV: a header row of the labels, one row per frame.
Status WriteAnglesCsv(const CoordinateTrack& track,
                      const std::filesystem::path& path);

}  // namespace trimo
