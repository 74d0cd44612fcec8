#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "trimo/skeleton/joints.h"

namespace trimo {

// The 25 Kinect joint centres of one person at one instant, in a world
// frame (metres, +y up).
using JointPositions = JointArray<Eigen::Vector3d>;

// Ground-truth human motion: one person's Kinect joint centres over time,
// sampled at a fixed rate. Readers of mocap files (BVH, ASF/AMC) produce
// these; the simulator plays them back.
// The most frames a motion file may hold: an hour at 120 Hz (a clip of
// 25 joints is 600 bytes a frame: 260 MB). Readers refuse more, so that a
// hostile file cannot take the machine's memory.
inline constexpr size_t kMaxMotionFrames = 432'000;
// The most joints (BVH, with end sites) or bones (ASF) a skeleton file may
// have: a human model has tens, a hand-detailed one a few hundred.
inline constexpr size_t kMaxSkeletonJoints = 10'000;

struct MotionClip {
  std::string name;          // where it came from (file name or motion)
  double frame_rate_hz = 0;  // samples per second
  std::vector<JointPositions> frames;

  // Time from the first frame to the last.
  double DurationSeconds() const {
    return frame_rate_hz > 0 && !frames.empty()
               ? static_cast<double>(frames.size() - 1) / frame_rate_hz
               : 0.0;
  }
};

// Head top to lowest foot joint of a frame, an estimate of body height used
// to check unit conversions (the head joint is the head's centre, so this
// is the height less about 10 cm).
double HeadToFootHeight(const JointPositions& joints);

}  // namespace trimo
