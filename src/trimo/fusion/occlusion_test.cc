#include "trimo/fusion/occlusion.h"

#include <gtest/gtest.h>

#include <vector>

namespace trimo {
namespace {

TEST(SegmentsCross, Equation332) {
  using V = Eigen::Vector2d;
  EXPECT_TRUE(SegmentsCross(V(0, 0), V(2, 2), V(0, 2), V(2, 0)));
  EXPECT_FALSE(SegmentsCross(V(0, 0), V(2, 0), V(0, 1), V(2, 1)));  // parallel
  EXPECT_FALSE(SegmentsCross(V(0, 0), V(1, 1), V(3, 0), V(2, 1)));  // apart
  EXPECT_FALSE(
      SegmentsCross(V(0, 0), V(2, 2), V(2, 2), V(3, 0)));  // touch at an end
  EXPECT_FALSE(SegmentsCross(V(0, 0), V(1, 0), V(2, -1),
                             V(2, 1)));  // boxes overlap in y only
}

// A body standing 2.5 m in front of the sensor, facing it (sensor space:
// +z away, the person's left at -x as seen by the sensor... positions only
// matter through the projection).
Body FacingBody() {
  Body b;
  b.tracking_id = 1;
  const double xs[kJointCount] = {0,     0,     0,    0,    -0.18, -0.2,  -0.21,
                                  -0.21, 0.18,  0.2,  0.21, 0.21,  -0.09, -0.1,
                                  -0.1,  -0.11, 0.09, 0.1,  0.1,   0.11,  0,
                                  -0.21, -0.2,  0.21, 0.2};
  const double ys[kJointCount] = {
      -0.1,  0.14,  0.43, 0.55,  0.32,  0.03,  -0.23, -0.3,  0.32,
      0.03,  -0.23, -0.3, -0.16, -0.59, -1.01, -1.07, -0.16, -0.59,
      -1.01, -1.07, 0.35, -0.39, -0.27, -0.39, -0.27};
  for (int j = 0; j < kJointCount; ++j) {
    b.joints[j] = {Eigen::Vector3d(xs[j], ys[j], 2.5), TrackingState::kTracked};
  }
  return b;
}

TEST(OcclusionCounts, ArmAcrossTheChestHidesTheTorso) {
  Body b = FacingBody();
  const PinholeCamera cam;
  const auto open = OcclusionCounts(b, cam);
  for (int j = 0; j < kJointCount; ++j)
    EXPECT_EQ(open[j], 0) << JointName(JointAt(j));
  // Right forearm swung across the chest, in front of it.
  b.joints[Index(JointType::kElbowRight)].position_in_sensor = {0.25, 0.05,
                                                                2.3};
  b.joints[Index(JointType::kWristRight)].position_in_sensor = {-0.12, 0.2,
                                                                2.25};
  b.joints[Index(JointType::kHandRight)].position_in_sensor = {-0.18, 0.22,
                                                               2.25};
  b.joints[Index(JointType::kHandTipRight)].position_in_sensor = {-0.24, 0.24,
                                                                  2.25};
  b.joints[Index(JointType::kThumbRight)].position_in_sensor = {-0.17, 0.26,
                                                                2.25};
  const auto shade = OcclusionCounts(b, cam);
  // The spine behind the forearm is occluded; the forearm is not.
  EXPECT_GT(shade[Index(JointType::kSpineMid)] +
                shade[Index(JointType::kSpineShoulder)],
            0);
  EXPECT_EQ(shade[Index(JointType::kWristRight)], 0);
  EXPECT_EQ(shade[Index(JointType::kElbowRight)], 0);
  // Inferred adds one; NotTracked is as good as fully hidden.
  b.joints[Index(JointType::kKneeLeft)].state = TrackingState::kInferred;
  b.joints[Index(JointType::kAnkleLeft)].state = TrackingState::kNotTracked;
  const auto marked = OcclusionCounts(b, cam);
  EXPECT_EQ(marked[Index(JointType::kKneeLeft)], 1);
  EXPECT_GE(marked[Index(JointType::kAnkleLeft)], 1000);
}

TEST(SelectViewsByOcclusion, Algorithm8) {
  auto pick = [](std::vector<int> shade) {
    return SelectViewsByOcclusion(shade);
  };
  EXPECT_EQ(pick({0, 2, 0, 1}), (std::vector<int>{0, 2}));
  EXPECT_EQ(pick({3, 2, 1, 4}), (std::vector<int>{2, 1}));  // at least n/2
  EXPECT_EQ(pick({0, 0, 0, 0}), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(pick({1, 0, 0}), (std::vector<int>{1, 2}));
  EXPECT_EQ(pick({5}), (std::vector<int>{0}));
  EXPECT_EQ(pick({1000, 2, 1000, 1000}),
            (std::vector<int>{1}));  // not tracked dropped
  EXPECT_TRUE(pick({}).empty());
}

}  // namespace
}  // namespace trimo
