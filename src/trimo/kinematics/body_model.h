#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "trimo/skeleton/joints.h"
#include "trimo/util/status.h"

namespace trimo {

// The coordinates (degrees of freedom) of trimo's body model, named and
// ordered as OpenSim's full-body gait models name them (gait2392 and
// Rajagopal 2015, arms included), with a two-degree neck added:
//   pelvis  6  tilt (about the pelvis's lateral axis z), list (forward
//              axis x), rotation (vertical axis y), and the position of the
//              hip centres' midpoint (tx, ty, tz, metres, world)
//   hips    3  flexion (z), adduction (x), internal rotation (y)
//   knees   1  flexion, positive (as Rajagopal's knee_angle)
//   ankles  1  dorsiflexion positive
//   lumbar  3  extension (z), bending (x), rotation (y)
//   neck    2  flexion (z, positive backward as lumbar_extension), bending
//   shoulders 3 flexion (z), adduction (x), internal rotation (y)
//   elbows  1  flexion
// Segment frames as OpenSim's: x forward, y up, z to the right, so that at
// all angles zero the body stands upright with arms hanging and feet flat.
// Each joint's rotations apply in the order listed (OpenSim's
// CustomJoint order), about the parent's axes as they turn; on the left
// the adduction and rotation axes point the other way, so that adduction
// and internal rotation are positive on both sides. The pelvis turns
// about the vertical first (rotation, then tilt, then list), so that tilt
// and list mean the same whichever way the person faces (OpenSim's order,
// tilt first, assumes walking along +x; the two agree at rotation 0).
enum class Coordinate : uint8_t {
  kPelvisTilt,
  kPelvisList,
  kPelvisRotation,
  kPelvisTx,
  kPelvisTy,
  kPelvisTz,
  kHipFlexionR,
  kHipAdductionR,
  kHipRotationR,
  kKneeAngleR,
  kAnkleAngleR,
  kHipFlexionL,
  kHipAdductionL,
  kHipRotationL,
  kKneeAngleL,
  kAnkleAngleL,
  kLumbarExtension,
  kLumbarBending,
  kLumbarRotation,
  kNeckFlexion,
  kNeckBending,
  kArmFlexR,
  kArmAddR,
  kArmRotR,
  kElbowFlexR,
  kArmFlexL,
  kArmAddL,
  kArmRotL,
  kElbowFlexL,
};
inline constexpr int kCoordinateCount = 29;

// Coordinate values: radians, but metres for the three pelvis translations.
using Coordinates = std::array<double, kCoordinateCount>;

constexpr int Index(Coordinate c) { return static_cast<int>(c); }
constexpr Coordinate CoordinateAt(int index) {
  return static_cast<Coordinate>(index);
}
// OpenSim's name ("knee_angle_r").
std::string_view CoordinateName(Coordinate c);
// The pelvis's tx, ty, tz (metres); every other coordinate is an angle.
bool IsTranslation(Coordinate c);

// The range of motion the inverse kinematics keeps a coordinate in
// (radians; none for the pelvis).
struct CoordinateRange {
  double low = 0, high = 0;
};
std::optional<CoordinateRange> RangeOf(Coordinate c);

// One joint of a fused skeleton as the kinematics takes it.
struct JointSample {
  bool valid = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, metres
  double sigma_m = 0;  // the fusion's error estimate; 0: unknown
};
using SkeletonSample = JointArray<JointSample>;

// A subject's body model: segment lengths and where each Kinect joint sits
// on its segment, in metres. Left and right are the same (a mirror).
struct BodyDimensions {
  double hip_half_width = 0;  // hip centre from the pelvis origin, along z
  // In the pelvis frame: from the hips' midpoint to SpineBase (the lumbar
  // joint).
  Eigen::Vector3d spine_base = Eigen::Vector3d::Zero();
  // In the torso frame, from SpineBase: SpineMid, SpineShoulder, Neck (the
  // neck joint) and the right shoulder centre (the left one mirrored).
  Eigen::Vector3d spine_mid = Eigen::Vector3d::Zero();
  Eigen::Vector3d spine_shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d neck = Eigen::Vector3d::Zero();
  Eigen::Vector3d shoulder_right = Eigen::Vector3d::Zero();
  // In the head frame, from Neck.
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  double upper_arm = 0, forearm = 0;
  double thigh = 0, shank = 0;
  // In the foot frame, from the ankle: the Kinect foot joint (x forward, y
  // up; the foot's pitch while it rests on the floor defines ankle 0).
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  // Frames the dimensions were measured from.
  int frames_used = 0;
};

// The joints the model places (19 of the 25: the hands beyond the wrists,
// the hand tips and the thumbs are left out, as their tracking is too poor
// to turn a segment by).
const std::vector<JointType>& ModelledJoints();

// Scales the model to a subject from a period of their fused skeletons,
// standing or walking: every length and offset is the median over the
// frames that have the joints it needs, left and right pooled (so a frame
// whose sides were swapped counts the same). Fails if fewer than 10 frames
// show the trunk and both legs.
StatusOr<BodyDimensions> ScaleBody(std::span<const SkeletonSample> frames);

// Where the model puts each modelled joint for coordinates `q`; the other
// joints are left empty.
JointArray<std::optional<Eigen::Vector3d>> ModelJoints(
    const BodyDimensions& body, const Coordinates& q);

// The angle at a hinge from three joint centres, model-free: 0 for a
// straight limb, growing as it folds (the knee from hip, knee and ankle;
// the elbow from shoulder, elbow and wrist). Radians.
double HingeAngle(const Eigen::Vector3d& proximal, const Eigen::Vector3d& hinge,
                  const Eigen::Vector3d& distal);

}  // namespace trimo
