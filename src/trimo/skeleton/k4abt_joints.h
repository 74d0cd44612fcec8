#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

#include "trimo/skeleton/joints.h"

namespace trimo {

// The Azure Kinect Body Tracking SDK's skeleton (k4abt_joint_id_t), which
// Orbbec's K4A wrapper reports the same way: 32 joints, positions in
// millimetres in the depth camera's space (+x right, +y down, +z forward).
inline constexpr int kK4abtJointCount = 32;

// The SDK's joint names in its index order ("PELVIS", "SPINE_NAVEL", ...).
const std::array<std::string_view, kK4abtJointCount>& K4abtJointNames();
// The index of the joint called `name`: case-insensitive, and the SDK's
// samples' spelling SPINE_NAVAL is taken for SPINE_NAVEL.
std::optional<int> K4abtJointFromName(std::string_view name);

// The K4ABT joint each Kinect v2 joint is taken from (docs/bridges.md has
// the table). CLAVICLE_*, NOSE, EYE_* and EAR_* have no Kinect v2 joint.
int K4abtJointOf(JointType joint);

// A K4ABT position (mm, +x right, +y down) in Kinect v2 camera space
// (metres, +x to the sensor's left, +y up), and back.
inline Eigen::Vector3d KinectFromK4abt(const Eigen::Vector3d& p_mm) {
  return Eigen::Vector3d(-p_mm.x(), -p_mm.y(), p_mm.z()) / 1000.0;
}
inline Eigen::Vector3d K4abtFromKinect(const Eigen::Vector3d& p_m) {
  return Eigen::Vector3d(-p_m.x(), -p_m.y(), p_m.z()) * 1000.0;
}

// The SDK's confidence levels (k4abt_joint_confidence_level_t) as
// tracking states: NONE 0 -> NotTracked, LOW 1 (predicted: out of view
// or occluded) -> Inferred, MEDIUM 2 and HIGH 3 -> Tracked. Nothing for a
// value outside 0..3.
std::optional<TrackingState> TrackingStateOfK4abtConfidence(int level);
// The level a tracking state is written as: 0, 1 or 2 (MEDIUM, the
// highest the SDK reports today).
int K4abtConfidenceOf(TrackingState state);

}  // namespace trimo
