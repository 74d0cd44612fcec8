#include "trimo/sim/tracker_fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace trimo {
namespace {

using J = JointType;

const Eigen::Vector3d& JointIn(const JointPositions& p, J j) {
  return p[Index(j)];
}

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

TrackerTurn TrackerTrunkTurn(const JointPositions& pose,
                             const Eigen::Vector3d& sensor_position,
                             const SkeletonErrorParams& e) {
  const Eigen::Vector3d hips = HipFacing(pose);
  const double hip_twist = SignedYaw(FeetFacing(pose), hips);
  const double shoulder_twist = SignedYaw(hips, ShoulderFacing(pose));
  const TrunkTurn bias =
      FacingTurnToward(pose, sensor_position, e.facing_bias_shoulders_deg,
                       e.facing_bias_hips_deg, e.facing_bias_exponent);
  TrackerTurn t;
  t.trunk.hips_rad = bias.hips_rad - (1 - e.hip_twist_gain) * hip_twist;
  t.arms_rad = t.trunk.hips_rad + (bias.shoulders_rad - bias.hips_rad);
  t.trunk.shoulders_rad =
      t.arms_rad - (1 - e.shoulder_twist_gain) * shoulder_twist;
  return t;
}

HardPose HardestPart(const JointPositions& pose,
                     const Eigen::Vector3d& sensor_position) {
  HardPose hardest;
  auto consider = [&](double difficulty, J part) {
    if (difficulty > hardest.difficulty) hardest = {difficulty, part};
  };
  const Eigen::Vector3d hips = HipFacing(pose);
  const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(hips);
  const Eigen::Vector3d& base = JointIn(pose, J::kSpineBase);
  const double head_y = JointIn(pose, J::kHead).y();
  struct Side {
    double sign;  // +1 left, -1 right
    J shoulder, elbow, wrist, knee, ankle;
  };
  const Side sides[] = {{1, J::kShoulderLeft, J::kElbowLeft, J::kWristLeft,
                         J::kKneeLeft, J::kAnkleLeft},
                        {-1, J::kShoulderRight, J::kElbowRight, J::kWristRight,
                         J::kKneeRight, J::kAnkleRight}};
  for (const Side& s : sides) {
    // A wrist from shoulder height (0) to over the head (1).
    const double shoulder_y = JointIn(pose, s.shoulder).y();
    if (head_y > shoulder_y + 1e-3) {
      consider(Clamp01((JointIn(pose, s.wrist).y() - shoulder_y) /
                       (head_y - shoulder_y)),
               s.elbow);
    }
    // A wrist or an ankle past the midline, by up to 15 cm.
    consider(Clamp01(-s.sign * left.dot(JointIn(pose, s.wrist) - base) / 0.15),
             s.wrist);
    consider(Clamp01(-s.sign * left.dot(JointIn(pose, s.ankle) - base) / 0.15),
             s.knee);
  }
  // Shoulders twisted against the hips, hard from 45 degrees.
  consider(
      Clamp01(std::abs(SignedYaw(hips, ShoulderFacing(pose))) / (M_PI / 4)),
      J::kSpineShoulder);
  // A side view: the arm on the far side.
  const double theta = SignedYaw(hips, sensor_position - base);
  const double side = std::pow(std::sin(theta), 2);
  // The sensor on the person's left (theta > 0) sees the right arm least.
  consider(side, theta > 0 ? J::kElbowRight : J::kElbowLeft);
  return hardest;
}

}  // namespace trimo
