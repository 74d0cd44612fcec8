#include "trimo/sim/body_model.h"

#include <gtest/gtest.h>

namespace trimo {
namespace {

using J = JointType;

double Length(const JointPositions& p, J a, J b) {
  return (p[Index(a)] - p[Index(b)]).norm();
}

TEST(BodyModel, StandingPoseIsAnUprightAdultFacingPlusZ) {
  const JointPositions p = StandingPose();
  EXPECT_NEAR(p[Index(J::kHead)].y(), 1.65, 0.01);
  EXPECT_GT(p[Index(J::kShoulderLeft)].x(), 0);  // left at +x
  EXPECT_LT(p[Index(J::kShoulderRight)].x(), 0);
  EXPECT_LT((FacingDirection(p) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_NEAR(HeadToFootHeight(p), 1.62, 0.02);
}

TEST(BodyModel, ParametricMotionsKeepBoneLengths) {
  const JointPositions rest = StandingPose();
  for (const std::string& name : ParametricMotionNames()) {
    auto motion = MakeParametricMotion(name);
    ASSERT_TRUE(motion) << name;
    for (double t = 0; t < 12; t += 0.37) {
      const JointPositions p = motion->PoseAt(t);
      for (const Bone& b : Bones()) {
        EXPECT_NEAR(Length(p, b.parent, b.child),
                    Length(rest, b.parent, b.child), 1e-9)
            << name << " t=" << t << " " << JointName(b.child);
      }
    }
  }
  EXPECT_FALSE(MakeParametricMotion("moonwalk"));
}

TEST(BodyModel, ArmSwingSwingsTheElbowsForwardAndBack) {
  auto motion = MakeParametricMotion("arm_swing");
  // Quarter period: left arm forward, right arm back.
  const JointPositions p = motion->PoseAt(0.75);
  EXPECT_GT(p[Index(J::kElbowLeft)].z(), 0.15);
  EXPECT_LT(p[Index(J::kElbowRight)].z(), -0.15);
  // The y of the elbow varies (Fig. 4.5a plots it).
  double lo = 10, hi = -10;
  for (double t = 0; t < 6; t += 0.05) {
    lo = std::min(lo, motion->PoseAt(t)[Index(J::kElbowLeft)].y());
    hi = std::max(hi, motion->PoseAt(t)[Index(J::kElbowLeft)].y());
  }
  EXPECT_GT(hi - lo, 0.03);
}

TEST(BodyModel, CrossedLegsCrossTheMidline) {
  auto motion = MakeParametricMotion("crossed_legs");
  // Mid-step of the left leg: its ankle crosses to -x.
  const JointPositions p = motion->PoseAt(7.0 / 8.0);
  EXPECT_LT(p[Index(J::kAnkleLeft)].x(), 0.0);
  EXPECT_GT(p[Index(J::kAnkleLeft)].z(), 0.1);
}

TEST(BodyModel, WalkGoesAroundACircleFacingItsWay) {
  auto motion = MakeParametricMotion("walk_arm_swing");
  const double period = motion->PeriodSeconds();
  EXPECT_NEAR(period, 2 * M_PI / 0.9, 1e-9);
  const JointPositions a = motion->PoseAt(0.0), b = motion->PoseAt(0.1);
  Eigen::Vector3d v = (b[0] - a[0]) / 0.1;
  v.y() = 0;
  EXPECT_NEAR(v.norm(), 0.9, 0.05);
  EXPECT_GT(v.normalized().dot(FacingDirection(a)), 0.95);
  // Back where it started after one lap.
  EXPECT_LT((motion->PoseAt(period)[0] - a[0]).norm(), 0.06);
}

TEST(ClipMotion, NormalizesPlacementAndLoops) {
  // A clip walking along -x at 1 m/s for 2 s, 10 Hz, 0.5 m above a floor.
  MotionClip clip;
  clip.name = "synthetic";
  clip.frame_rate_hz = 10;
  for (int f = 0; f < 20; ++f) {
    JointPositions p = StandingPose();
    // Turn to face -x: (x, z) -> (-z, x)... rotate -90 degrees about y.
    for (auto& q : p)
      q = Eigen::Vector3d(-q.z(), q.y() + 0.5, q.x()) +
          Eigen::Vector3d(5 - 0.1 * f, 0, 7);
    clip.frames.push_back(p);
  }
  ClipMotion motion(clip);
  const JointPositions first = motion.PoseAt(0);
  const JointPositions last = motion.PoseAt(1.9);
  // Travel now along +z, centred on the origin, feet on the floor.
  EXPECT_NEAR(first[0].z(), -0.95, 1e-9);
  EXPECT_NEAR(last[0].z(), 0.95, 1e-9);
  EXPECT_NEAR(first[0].x(), 0, 1e-9);
  EXPECT_NEAR(
      std::min(first[Index(J::kFootLeft)].y(), first[Index(J::kAnkleLeft)].y()),
      0.03, 1e-9);
  EXPECT_GT(FacingDirection(first).z(), 0.99);
  // Interpolated between samples; then played backward, with no jump
  // (the walker walks back), and forward again.
  EXPECT_NEAR(motion.PoseAt(0.05)[0].z(), -0.9, 1e-9);
  EXPECT_NEAR(motion.PeriodSeconds(), 3.8, 1e-12);
  EXPECT_NEAR(motion.PoseAt(1.95)[0].z(), 0.9, 1e-9);
  EXPECT_NEAR(motion.PoseAt(3.75)[0].z(), -0.9, 1e-9);
  EXPECT_NEAR(motion.PoseAt(3.85)[0].z(), -0.9, 1e-9);
  for (double t = 0; t < 8; t += 0.01)
    EXPECT_LT((motion.PoseAt(t + 0.01)[0] - motion.PoseAt(t)[0]).norm(),
              0.0101)  // 1 m/s
        << t;
}

}  // namespace
}  // namespace trimo
