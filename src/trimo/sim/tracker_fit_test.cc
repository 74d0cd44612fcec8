#include "trimo/sim/tracker_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "trimo/sim/body_model.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

using J = JointType;
using testing::OnePersonScene;
using testing::QuietParams;
using testing::SensorAt;

constexpr double kDeg = M_PI / 180;

// Turns the joints of `pose` in `joints` about the vertical through
// SpineBase by `rad`.
void Turn(JointPositions& pose, std::initializer_list<J> joints, double rad) {
  const Eigen::Vector3d base = pose[Index(J::kSpineBase)];
  const Eigen::AngleAxisd r(rad, Eigen::Vector3d::UnitY());
  for (J j : joints) pose[Index(j)] = base + r * (pose[Index(j)] - base);
}

TEST(TrackerFit, SideViewTurnsTheTrunkTowardTheSensor) {
  SkeletonErrorParams e;
  const JointPositions pose = StandingPose();  // facing +z, left at +x
  // A sensor on the left (+x): theta = +90 degrees, the full amplitudes;
  // feet and shoulders face as the hips do, so no twist.
  const TrunkTurn side = TrackerTrunkTurn(pose, {3, 1, 0}, e).trunk;
  EXPECT_NEAR(side.hips_rad, e.facing_bias_hips_deg * kDeg, 1e-9);
  EXPECT_NEAR(side.shoulders_rad, e.facing_bias_shoulders_deg * kDeg, 1e-9);
  EXPECT_NEAR(side.ForJoint(J::kSpineMid),
              0.5 * (side.hips_rad + side.shoulders_rad), 1e-12);
  EXPECT_EQ(side.ForJoint(J::kKneeLeft), side.hips_rad);
  EXPECT_EQ(side.ForJoint(J::kHandRight), side.shoulders_rad);
  // On the right, the other way; in front, nothing.
  EXPECT_NEAR(TrackerTrunkTurn(pose, {-3, 1, 0}, e).trunk.shoulders_rad,
              -e.facing_bias_shoulders_deg * kDeg, 1e-9);
  const TrunkTurn front = TrackerTrunkTurn(pose, {0, 1, 3}, e).trunk;
  EXPECT_NEAR(front.hips_rad, 0, 1e-9);
  EXPECT_NEAR(front.shoulders_rad, 0, 1e-9);
}

TEST(TrackerFit, TwistsAreShrunkByTheirGains) {
  SkeletonErrorParams e;
  JointPositions pose = StandingPose();
  // Shoulders twisted 40 degrees against the hips, seen from the front:
  // the shoulders come back by (1 - 0.65) x 40 = 14 degrees.
  Turn(pose,
       {J::kSpineShoulder, J::kShoulderLeft, J::kShoulderRight, J::kNeck,
        J::kHead},
       40 * kDeg);
  const TrackerTurn twisted = TrackerTrunkTurn(pose, {0, 1, 3}, e);
  const TrunkTurn& t = twisted.trunk;
  EXPECT_NEAR(t.hips_rad, 0, 1e-9);
  EXPECT_NEAR(t.shoulders_rad, -(1 - e.shoulder_twist_gain) * 40 * kDeg, 1e-9);
  // The arms are not brought back with the shoulder line.
  EXPECT_NEAR(twisted.arms_rad, 0, 1e-9);
  // Hips twisted 20 degrees on the feet (and the shoulders with them): the
  // hips back by 0.12 x 20 = 2.4 degrees, the shoulders by 2.4 + 0.35 x 0.
  JointPositions on_feet = StandingPose();
  Turn(on_feet,
       {J::kHipLeft, J::kHipRight, J::kShoulderLeft, J::kShoulderRight},
       20 * kDeg);
  const TrackerTurn on_feet_turn = TrackerTrunkTurn(on_feet, {0, 1, 3}, e);
  const TrunkTurn& h = on_feet_turn.trunk;
  // The sensor is now 20 degrees to the hips' right: the facing bias adds
  // -A sin(20)^4 to each.
  const double s4 = std::pow(std::sin(20 * kDeg), 4);
  EXPECT_NEAR(
      h.hips_rad,
      -e.facing_bias_hips_deg * kDeg * s4 - (1 - e.hip_twist_gain) * 20 * kDeg,
      1e-9);
  EXPECT_NEAR(h.shoulders_rad,
              -e.facing_bias_shoulders_deg * kDeg * s4 -
                  (1 - e.hip_twist_gain) * 20 * kDeg,
              1e-9);
  // No shoulder twist: the arms turn as the shoulders.
  EXPECT_NEAR(on_feet_turn.arms_rad, h.shoulders_rad, 1e-9);
}

TEST(TrackerFit, HardPosesNameTheirPart) {
  const Eigen::Vector3d front(0, 1, 3);
  EXPECT_EQ(HardestPart(StandingPose(), front).difficulty, 0.0);
  JointPositions raised = StandingPose();
  // The right wrist over the head.
  raised[Index(J::kWristRight)] = {-0.2, 1.9, 0};
  const HardPose arm = HardestPart(raised, front);
  EXPECT_EQ(arm.difficulty, 1.0);
  EXPECT_EQ(arm.part, J::kElbowRight);
  // A left ankle 7.5 cm past the midline: half as hard, the left leg.
  JointPositions crossed = StandingPose();
  crossed[Index(J::kAnkleLeft)].x() = -0.075;
  const HardPose leg = HardestPart(crossed, front);
  EXPECT_NEAR(leg.difficulty, 0.5, 1e-9);
  EXPECT_EQ(leg.part, J::kKneeLeft);
  // Seen from its left, the right arm is the far one.
  const HardPose side = HardestPart(StandingPose(), {3, 1, 0});
  EXPECT_NEAR(side.difficulty, 1.0, 1e-9);
  EXPECT_EQ(side.part, J::kElbowRight);
}

TEST(TrackerFit, SimulatedSideViewIsTurnedAndKeepsBoneLengths) {
  // With every other error off, a sensor at the person's left reports the
  // shoulder line turned by the shoulders' amplitude toward it, the hip
  // line by the hips', and every bone as long as it is.
  SimulationParams params = QuietParams();
  params.skeleton.facing_bias_shoulders_deg = 24;
  params.skeleton.facing_bias_hips_deg = 14;
  // The far side's joints are Inferred: no offset, so that they are where
  // the fit puts them.
  params.skeleton.inferred_error_min_m = 0;
  params.skeleton.inferred_error_max_m = 0;
  const JointPositions pose = StandingPose();
  const Scene scene = OnePersonScene(pose);
  const VirtualSensor sensor = SensorAt({3, 1.1, 0});
  SensorSimulator sim(sensor, params, 2);
  const BodyFrame f = sim.Measure(scene, 0.0);
  ASSERT_EQ(f.bodies.size(), 1u);
  JointPositions seen;
  for (int j = 0; j < kJointCount; ++j)
    seen[j] =
        sensor.world_from_sensor * f.bodies[0].joints[j].position_in_sensor;
  const auto yaw_of = [](const JointPositions& p, J l, J r) {
    const Eigen::Vector3d v = p[Index(l)] - p[Index(r)];
    return std::atan2(v.x(), v.z());
  };
  EXPECT_NEAR(yaw_of(seen, J::kShoulderLeft, J::kShoulderRight) -
                  yaw_of(pose, J::kShoulderLeft, J::kShoulderRight),
              24 * kDeg, 1e-6);
  EXPECT_NEAR(yaw_of(seen, J::kHipLeft, J::kHipRight) -
                  yaw_of(pose, J::kHipLeft, J::kHipRight),
              14 * kDeg, 1e-6);
  for (int j = 0; j < kJointCount; ++j) {
    const auto parent = ParentJoint(JointAt(j));
    if (!parent) continue;
    EXPECT_NEAR((seen[j] - seen[Index(*parent)]).norm(),
                (pose[j] - pose[Index(*parent)]).norm(), 1e-9)
        << JointName(JointAt(j));
  }
}

}  // namespace
}  // namespace trimo
