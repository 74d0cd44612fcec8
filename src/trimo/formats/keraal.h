#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <vector>

#include "trimo/formats/text_file.h"
#include "trimo/skeleton/joints.h"
#include "trimo/util/status.h"

namespace trimo {

// The text layouts of the KERAAL dataset (Nguyen et al., "A Medical
// Low-Back Pain Physical Rehabilitation Database for Human Body Movement
// Analysis", IJCNN 2024), where one Kinect v2 and a marker system record a
// person at once. No package reads them; both are written by hand here.
// Neither has a header or time stamps; both start at the same instant.

// The Kinect's file: one line per frame at 30 Hz, 175 numbers: for each of
// the 25 joints in Kinect v2 JointType order x y z (metres, camera space)
// then the joint's orientation qx qy qz qw. No tracking states: a joint
// at exactly (0, 0, 0) is not given.
inline constexpr double kKeraalKinectRateHz = 30.0;
inline constexpr int kKeraalKinectNumbers = 25 * 7;
StatusOr<std::vector<JointArray<std::optional<Eigen::Vector3d>>>>
ParseKeraalKinect(const TextFile& file);

// The marker system's file: one line per frame (about 60 Hz), 119 numbers:
// for each of 17 rigid marker clusters strapped on segments x y z
// (millimetres, the lab frame, z up) then qx qy qz qw, the rotation of
// cluster-local offsets into the lab frame.
enum class KeraalCluster {
  kRightForearm,
  kLeftForearm,
  kRightArm,
  kLeftArm,
  kChest,
  kRightThigh,
  kLeftThigh,
  kRightShoulder,
  kLeftShoulder,
  kRightHand,
  kLeftHand,
  kRightFoot,
  kLeftFoot,
  kHips,
  kHead,
  kRightTibia,
  kLeftTibia,
};
inline constexpr int kKeraalClusters = 17;
inline constexpr int kKeraalMarkerNumbers = kKeraalClusters * 7;
// A cluster's pose, in metres; not valid where the file gives a zero
// quaternion (the cluster was not seen).
struct KeraalClusterPose {
  bool valid = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};
using KeraalMarkerFrame = std::array<KeraalClusterPose, kKeraalClusters>;
StatusOr<std::vector<KeraalMarkerFrame>> ParseKeraalMarkers(
    const TextFile& file);

// Which of the two a file is, by its first line's count of numbers.
enum class KeraalLayout { kKinect, kMarkers };
StatusOr<KeraalLayout> KeraalLayoutOf(const TextFile& file);

// The cluster a Kinect joint moves with, whose frame its constant offset
// is fitted in: the spine base and hips with the hips, the spine with the
// chest, the neck and head with the head, each elbow with its upper arm,
// wrist with its forearm, hand (tip, thumb) with its hand, knee with its
// thigh, ankle with its tibia, foot with its foot.
KeraalCluster KeraalClusterOf(JointType joint);

}  // namespace trimo
