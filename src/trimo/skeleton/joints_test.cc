#include "trimo/skeleton/joints.h"

#include <gtest/gtest.h>

#include <set>

#include "trimo/skeleton/body_frame.h"

namespace trimo {
namespace {

// The JointType enumeration of the Kinect for Windows SDK 2.0
// (Kinect.h, JointType_*), in order.
TEST(Joints, NamesFollowTheSdkOrder) {
  const char* sdk[] = {
      "SpineBase",     "SpineMid",    "Neck",       "Head",
      "ShoulderLeft",  "ElbowLeft",   "WristLeft",  "HandLeft",
      "ShoulderRight", "ElbowRight",  "WristRight", "HandRight",
      "HipLeft",       "KneeLeft",    "AnkleLeft",  "FootLeft",
      "HipRight",      "KneeRight",   "AnkleRight", "FootRight",
      "SpineShoulder", "HandTipLeft", "ThumbLeft",  "HandTipRight",
      "ThumbRight"};
  for (int i = 0; i < kJointCount; ++i) {
    EXPECT_EQ(JointName(JointAt(i)), sdk[i]) << i;
    EXPECT_EQ(JointFromName(sdk[i]), JointAt(i));
  }
  EXPECT_FALSE(JointFromName("Pelvis").has_value());
}

TEST(Joints, BonesFormATreeRootedAtSpineBase) {
  std::set<JointType> children;
  for (const Bone& b : Bones()) {
    EXPECT_TRUE(children.insert(b.child).second) << JointName(b.child);
    EXPECT_NE(b.child, JointType::kSpineBase);
  }
  EXPECT_EQ(children.size(), 24u);
  // Every joint reaches the root by following parents, in at most 25 steps.
  for (JointType j : AllJoints()) {
    JointType at = j;
    int steps = 0;
    while (auto parent = ParentJoint(at)) {
      at = *parent;
      ASSERT_LT(++steps, kJointCount);
    }
    EXPECT_EQ(at, JointType::kSpineBase) << JointName(j);
  }
  EXPECT_EQ(ParentJoint(JointType::kThumbLeft), JointType::kWristLeft);
  EXPECT_EQ(ParentJoint(JointType::kHandTipRight), JointType::kHandRight);
  EXPECT_EQ(ParentJoint(JointType::kNeck), JointType::kSpineShoulder);
}

TEST(Joints, MirrorSwapsSidesByName) {
  for (JointType j : AllJoints()) {
    const std::string name(JointName(j));
    const std::string mirrored(JointName(MirrorJoint(j)));
    EXPECT_EQ(MirrorJoint(MirrorJoint(j)), j);
    std::string expected = name;
    if (auto p = name.find("Left"); p != std::string::npos) {
      expected.replace(p, 4, "Right");
    } else if (auto q = name.find("Right"); q != std::string::npos) {
      expected.replace(q, 5, "Left");
    }
    EXPECT_EQ(mirrored, expected);
  }
}

TEST(Joints, TrackingStatesHaveSdkValues) {
  EXPECT_EQ(TrackingStateFromInt(0), TrackingState::kNotTracked);
  EXPECT_EQ(TrackingStateFromInt(1), TrackingState::kInferred);
  EXPECT_EQ(TrackingStateFromInt(2), TrackingState::kTracked);
  EXPECT_FALSE(TrackingStateFromInt(3).has_value());
  EXPECT_FALSE(TrackingStateFromInt(-1).has_value());
}

TEST(BodyFrame, ValidationNamesTheBadJoint) {
  BodyFrame frame;
  frame.sensor_id = SensorId{3};
  frame.bodies.resize(1);
  frame.bodies[0].joints[Index(JointType::kWristLeft)] = {
      Eigen::Vector3d(0, std::nan(""), 1), TrackingState::kTracked};
  const Status s = ValidateBodyFrame(frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("WristLeft"), std::string::npos) << s.message();

  // A NotTracked joint may carry anything.
  frame.bodies[0].joints[Index(JointType::kWristLeft)].state =
      TrackingState::kNotTracked;
  EXPECT_TRUE(ValidateBodyFrame(frame).ok());

  frame.bodies.resize(7);
  for (size_t i = 0; i < frame.bodies.size(); ++i)
    frame.bodies[i].tracking_id = i;
  EXPECT_FALSE(ValidateBodyFrame(frame).ok());
}

TEST(BodyFrame, JointsBeyondAnySensorsRangeAreRejected) {
  BodyFrame frame;
  frame.bodies.resize(1);
  frame.bodies[0].joints[Index(JointType::kHead)] = {Eigen::Vector3d(0, 0, 99),
                                                     TrackingState::kTracked};
  EXPECT_TRUE(ValidateBodyFrame(frame).ok());
  frame.bodies[0].joints[Index(JointType::kHead)].position_in_sensor.z() =
      1e308;
  const Status s = ValidateBodyFrame(frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Head is 1e+308 m"), std::string::npos)
      << s.message();
  // Overflowing the norm (inf) is refused too.
  frame.bodies[0].joints[Index(JointType::kHead)].position_in_sensor = {
      1e308, 1e308, 1e308};
  EXPECT_FALSE(ValidateBodyFrame(frame).ok());
}

TEST(BodyFrame, DuplicateTrackingIdsAreRejected) {
  BodyFrame frame;
  frame.bodies.resize(2);
  frame.bodies[0].tracking_id = frame.bodies[1].tracking_id = 7;
  EXPECT_FALSE(ValidateBodyFrame(frame).ok());
}

}  // namespace
}  // namespace trimo
