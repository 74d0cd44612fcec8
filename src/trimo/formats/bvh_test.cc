#include "trimo/formats/bvh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "trimo/formats/test_data.h"
#include "trimo/formats/test_points.h"

namespace trimo {
namespace {

using testing::ExpectNear;

using ::testing::HasSubstr;

constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;

TEST(Bvh, ReadsCmuWalkHeaderAndFrames) {
  auto bvh = ReadBvh(testing::DataPath("mocap/cmu/131_01.bvh"));
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  // From the file's MOTION header and its README: 994 frames at 120 fps,
  // 31 joints, 96 channels.
  EXPECT_EQ(bvh->frame_count(), 994u);
  EXPECT_EQ(bvh->values.size(), 994u * static_cast<size_t>(bvh->channel_count));
  EXPECT_NEAR(bvh->frame_time_s, 0.0083333, 1e-9);
  EXPECT_EQ(bvh->channel_count, 96);
  int joints = 0;
  for (const auto& j : bvh->joints) joints += j.end_site ? 0 : 1;
  EXPECT_EQ(joints, 31);
  EXPECT_EQ(bvh->joints[0].name, "Hips");
  EXPECT_EQ(bvh->joints[0].channels.size(), 6u);
}

// Expected values: tools/mocap_reference.py, by hand from the OFFSETs and
// the first MOTION row.
TEST(Bvh, ForwardKinematicsMatchesHandComputation) {
  auto bvh = ReadBvh(testing::DataPath("mocap/cmu/131_01.bvh"));
  ASSERT_TRUE(bvh.ok());
  const auto names = bvh->PointNames();
  const auto points = bvh->PointPositions(0);
  auto at = [&](const std::string& n) {
    return testing::PointNamed(names, points, n);
  };
  ExpectNear(at("Hips"), {5.230000, 16.900200, -33.898600}, 1e-6);
  ExpectNear(at("LeftHip"), {6.358534, 15.039918, -33.711233}, 1e-5);
  ExpectNear(at("LeftKnee"), {7.887930, 8.196330, -31.719047}, 1e-5);
}

TEST(Bvh, MotionHasKinectJointsInMetresAndAPlausibleHeight) {
  auto clip = ReadBvhMotion(testing::DataPath("mocap/cmu/131_01.bvh"));
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frames.size(), 994u);
  EXPECT_NEAR(clip->frame_rate_hz, 120.0, 1e-3);
  // The CMU conversion is in ASF units (1/0.45 inch).
  const Eigen::Vector3d knee_m =
      Eigen::Vector3d(7.887930, 8.196330, -31.719047) * kCmuMetresPerUnit;
  ExpectNear(clip->frames[0][Index(JointType::kKneeLeft)], knee_m, 1e-6);
  // Head centre to foot of a walking adult.
  for (size_t f : {size_t{0}, size_t{500}, size_t{993}}) {
    const double h = HeadToFootHeight(clip->frames[f]);
    EXPECT_GT(h, 1.2) << f;
    EXPECT_LT(h, 1.9) << f;
  }
  // Left is left: in the CMU skeleton (facing +z) the subject's left hip
  // OFFSET is +x, so HipLeft must lie at +x of HipRight at the start.
  EXPECT_GT(clip->frames[0][Index(JointType::kHipLeft)].x(),
            clip->frames[0][Index(JointType::kHipRight)].x());
}

TEST(Bvh, AnyChannelOrderAndNesting) {
  // A two-joint chain whose child rotates X then Z (listed X first: R =
  // Rx * Rz). With Rx(90) Rz(90) the child's offset (1,0,0) maps to
  // Rx(90) * (0,1,0) = (0,0,1).
  const auto file = TextFile::FromString("t.bvh", R"(HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
  JOINT B
  {
    OFFSET 0 1 0
    CHANNELS 2 Xrotation Zrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.5
1 2 3 90 90
)");
  auto bvh = ParseBvh(file);
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  ASSERT_EQ(bvh->joints.size(), 3u);
  EXPECT_EQ(bvh->joints[2].name, "B_end");
  const auto p = bvh->PointPositions(0);
  ExpectNear(p[0], {1, 2, 3}, 1e-12);
  ExpectNear(p[1], {1, 3, 3}, 1e-12);
  ExpectNear(p[2], {1, 3, 4}, 1e-12);
}

TEST(Bvh, BadFilesNameFileLineAndExpectation) {
  const std::string good_head =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\nMOTION\n";
  struct Case {
    std::string text;
    std::string line;
    std::string what;
  };
  const Case cases[] = {
      {good_head + "Frames: 2\nFrame Time: 0.1\n1\n", "t.bvh:10",
       "ends after 1 of 2"},
      {good_head + "Frames: 1\nFrame Time: 0.1\n1 2\n", "t.bvh:10",
       "has 2 values, expected 1"},
      {good_head + "Frames: 1\nFrame Time: 0.1\nx\n", "t.bvh:10",
       "'x', expected a finite number"},
      {good_head + "Frames: 1\nFrame Time: 0.1\nnan\n", "t.bvh:10", "finite"},
      {good_head + "Frames: one\n", "t.bvh:8", "Frames: <count>"},
      {good_head + "Frames: 1\nFrame Time: -1\n", "t.bvh:9", "positive"},
      {good_head + "Frames: 432001\nFrame Time: 0.1\n0\n", "t.bvh:8",
       "432001 frames: more than trimo reads (432000"},
      {"HIERARCHY\nROOT A\n{\n OFFSET 0 zero 0\n}\nMOTION\n", "t.bvh:4",
       "OFFSET coordinate"},
      {"HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 "
       "Wrotation\n}\nMOTION\n",
       "t.bvh:5", "unknown channel"},
      {"HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n", "t.bvh",
       "no MOTION"},
  };
  std::string wide = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n";
  for (int j = 0; j < 10'000; ++j)
    wide += " JOINT j\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n }\n";
  const Case too_wide = {wide + "}\nMOTION\n",
                         "t.bvh:", "more than 10000 joints"};
  std::vector<Case> all(std::begin(cases), std::end(cases));
  all.push_back(too_wide);
  for (const Case& c : all) {
    auto bvh = ParseBvh(TextFile::FromString("t.bvh", c.text));
    ASSERT_FALSE(bvh.ok()) << c.text;
    EXPECT_THAT(bvh.status().message(), HasSubstr(c.line)) << c.text;
    EXPECT_THAT(bvh.status().message(), HasSubstr(c.what)) << c.text;
  }
}

TEST(Bvh, MissingFileIsNamed) {
  auto bvh = ReadBvh("/nonexistent/walk.bvh");
  ASSERT_FALSE(bvh.ok());
  EXPECT_THAT(bvh.status().message(), HasSubstr("/nonexistent/walk.bvh"));
}

TEST(Bvh, UnitsAreGuessedFromHeight) {
  EXPECT_EQ(GuessMetresPerUnit(1.75), 1.0);
  EXPECT_NEAR(GuessMetresPerUnit(31.0), kCmuMetresPerUnit, 1e-12);
  EXPECT_EQ(GuessMetresPerUnit(68.0), 0.0254);
  EXPECT_EQ(GuessMetresPerUnit(175.0), 0.01);
  EXPECT_EQ(GuessMetresPerUnit(1750.0), 0.001);
  EXPECT_EQ(GuessMetresPerUnit(0.01), 0.0);
}

TEST(Bvh, MixamoNamesMapToKinect) {
  // A minimal Mixamo-style body: every Kinect joint must come out, the
  // derived ones where the rules say.
  const auto file = TextFile::FromString("m.bvh", R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 100 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Neck { OFFSET 0 40 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Head { OFFSET 0 10 0 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 20 0 } }
      JOINT LeftArm { OFFSET 20 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftForeArm { OFFSET 30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT LeftHand { OFFSET 30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
            End Site { OFFSET 10 0 0 } } } }
      JOINT RightArm { OFFSET -20 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightForeArm { OFFSET -30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT RightHand { OFFSET -30 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
            End Site { OFFSET -10 0 0 } } } } } }
  JOINT LeftUpLeg { OFFSET 10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftToeBase { OFFSET 0 -8 12 CHANNELS 3 Zrotation Xrotation Yrotation
          End Site { OFFSET 0 0 5 } } } } }
  JOINT RightUpLeg { OFFSET -10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightLeg { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightFoot { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightToeBase { OFFSET 0 -8 12 CHANNELS 3 Zrotation Xrotation Yrotation
          End Site { OFFSET 0 0 5 } } } } }
}
MOTION
Frames: 1
Frame Time: 0.033333
0 100 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)");
  auto bvh = ParseBvh(file);
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  auto clip = BvhToMotion(*bvh, "m.bvh", {.metres_per_unit = 0.01});
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  const JointPositions& j = clip->frames[0];
  // Root at 100 + 100 cm (OFFSET plus position channel).
  ExpectNear(j[Index(JointType::kSpineBase)], {0, 2.0, 0}, 1e-12);
  ExpectNear(j[Index(JointType::kShoulderLeft)], {0.2, 2.5, 0}, 1e-12);
  ExpectNear(j[Index(JointType::kWristLeft)], {0.8, 2.5, 0}, 1e-12);
  // Hand a third of the forearm past the wrist (derived rule).
  ExpectNear(j[Index(JointType::kHandLeft)], {0.89, 2.5, 0}, 1e-12);
  ExpectNear(j[Index(JointType::kKneeRight)], {-0.1, 1.55, 0}, 1e-12);
  ExpectNear(j[Index(JointType::kFootRight)], {-0.1, 1.02, 0.12}, 1e-12);
  ExpectNear(j[Index(JointType::kHead)], {0, 2.7, 0}, 1e-12);
  ExpectNear(j[Index(JointType::kNeck)], {0, 2.55, 0}, 1e-12);
}

TEST(Bvh, ANegativeUnitIsAnError) {
  // The option is checked before the file is mapped to Kinect joints.
  auto bvh = ParseBvh(TextFile::FromString("t.bvh", R"(HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 1
Frame Time: 0.5
1 2 3
)"));
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  MotionReadOptions o;
  o.metres_per_unit = -0.01;
  EXPECT_EQ(BvhToMotion(*bvh, "t.bvh", o).status().message(),
            "option metres_per_unit is -0.01, not in [0, 1000]");
}

}  // namespace
}  // namespace trimo
