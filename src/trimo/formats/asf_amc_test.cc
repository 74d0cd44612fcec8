#include "trimo/formats/asf_amc.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "trimo/formats/one_bone_asf.h"
#include "trimo/formats/test_data.h"
#include "trimo/formats/test_points.h"

namespace trimo {
namespace {

using testing::ExpectNear;

using ::testing::HasSubstr;

TEST(Asf, ReadsCmuSkeleton) {
  auto asf = ReadAsf(testing::DataPath("mocap/cmu/35.asf"));
  ASSERT_TRUE(asf.ok()) << asf.status().ToString();
  // 30 bones in :bonedata (ids 1..30), lengths in units of 0.45.
  EXPECT_EQ(asf->bones.size(), 30u);
  EXPECT_DOUBLE_EQ(asf->length_unit, 0.45);
  EXPECT_NEAR(asf->MetresPerUnit(), 0.0254 / 0.45, 1e-15);
  EXPECT_TRUE(asf->degrees);
  // Parents come before children.
  for (size_t b = 0; b < asf->bones.size(); ++b) {
    EXPECT_LT(asf->bones[b].parent, static_cast<int>(b));
  }
}

TEST(Amc, ReadsAllFramesOfCmuWalk) {
  auto asf = ReadAsf(testing::DataPath("mocap/cmu/35.asf"));
  ASSERT_TRUE(asf.ok());
  auto file = TextFile::Read(testing::DataPath("mocap/cmu/35_01.amc"));
  ASSERT_TRUE(file.ok());
  auto amc = ParseAmc(*file, *asf);
  ASSERT_TRUE(amc.ok()) << amc.status().ToString();
  EXPECT_EQ(amc->frames.size(), 358u);  // README: 358 frames at 120 Hz
  EXPECT_EQ(amc->frames[0].root.size(), 6u);
  EXPECT_DOUBLE_EQ(amc->frames[0].root[0], 4.40047);
}

// Expected values: tools/mocap_reference.py, by hand from the ASF's
// directions, lengths and axes and the first AMC frame.
TEST(Amc, ForwardKinematicsMatchesHandComputation) {
  auto asf = ReadAsf(testing::DataPath("mocap/cmu/35.asf"));
  ASSERT_TRUE(asf.ok());
  auto amc =
      ParseAmc(*TextFile::Read(testing::DataPath("mocap/cmu/35_01.amc")), *asf);
  ASSERT_TRUE(amc.ok());
  const auto names = asf->PointNames();
  const auto points = AsfPointPositions(*asf, amc->frames[0]);
  auto at = [&](const std::string& n) {
    return testing::PointNamed(names, points, n);
  };
  ExpectNear(at("root"), {4.400470, 17.893400, -21.098600}, 1e-6);
  ExpectNear(at("lhipjoint"), {5.827088, 15.809850, -20.331267}, 1e-5);
  ExpectNear(at("lfemur"), {5.439831, 9.388601, -16.653236}, 1e-5);
}

TEST(AsfAmc, MotionInMetresWithPlausibleHeight) {
  auto clip = ReadAsfAmcMotion(testing::DataPath("mocap/cmu/35_01.amc"));
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frames.size(), 358u);
  EXPECT_EQ(clip->frame_rate_hz, 120.0);
  const double s = 0.0254 / 0.45;
  ExpectNear(clip->frames[0][Index(JointType::kKneeLeft)],
             Eigen::Vector3d(5.439831, 9.388601, -16.653236) * s, 1e-6);
  // Head centre to foot: a subject of about 1.7 m stands some 1.5-1.65 m
  // from the head joint down.
  for (size_t f = 0; f < clip->frames.size(); f += 50) {
    const double h = HeadToFootHeight(clip->frames[f]);
    EXPECT_GT(h, 1.4) << f;
    EXPECT_LT(h, 1.8) << f;
  }
  // Walking: the pelvis moves forward over a metre in three seconds.
  const Eigen::Vector3d travel =
      clip->frames.back()[0] - clip->frames.front()[0];
  EXPECT_GT(Eigen::Vector2d(travel.x(), travel.z()).norm(), 1.0);
}

TEST(AsfAmc, FindsSkeletonByCmuNaming) {
  auto asf = FindAsfFor(testing::DataPath("mocap/cmu/35_01.amc"));
  ASSERT_TRUE(asf.ok());
  EXPECT_EQ(asf->filename(), "35.asf");
  auto missing = FindAsfFor("/tmp/nowhere/12_03.amc");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("12.asf"));
}

TEST(Amc, BadFramesNameLineAndProblem) {
  auto asf = ParseAsf(TextFile::FromString("t.asf", testing::kOneBoneAsf));
  ASSERT_TRUE(asf.ok()) << asf.status().ToString();
  struct Case {
    std::string text, line, what;
  };
  const Case cases[] = {
      {":FULLY-SPECIFIED\n1\nroot 0 0 0 0 0 0\nup 1\n", "t.amc:4",
       "has 1 values, expected 2"},
      {"1\nroot 0 0 0 0 0 0\nup 1 x\n", "t.amc:3",
       "'x' of 'up' is not a finite number"},
      {"1\nroot 0 0 0 0 0 0\narm 1 2\n", "t.amc:3", "unknown bone 'arm'"},
      {"1\nroot 0 0 0 0 0 0\n2\nroot 0 0 0 0 0 0\nup 0 0\n", "t.amc:3",
       "lacks bone 'up'"},
      {"1\nroot 0 0 0\nup 0 0\n", "t.amc:2", "root has 3 values, expected 6"},
      {"1\nroot 0 0 0 0 0 0\nup 0 0\n3\n", "t.amc:4",
       "frame number 3, expected 2"},
      {"root 0 0 0 0 0 0\n", "t.amc:1", "expected a frame number"},
  };
  for (const Case& c : cases) {
    auto amc = ParseAmc(TextFile::FromString("t.amc", c.text), *asf);
    ASSERT_FALSE(amc.ok()) << c.text;
    EXPECT_THAT(amc.status().message(), HasSubstr(c.line)) << c.text;
    EXPECT_THAT(amc.status().message(), HasSubstr(c.what)) << c.text;
  }
  // And a good one: rz 90 turns the bone from +y to -x.
  auto amc = ParseAmc(
      TextFile::FromString("t.amc", "1\nroot 1 0 0 0 0 0\nup 0 90\n"), *asf);
  ASSERT_TRUE(amc.ok()) << amc.status().ToString();
  const auto p = AsfPointPositions(*asf, amc->frames[0]);
  ExpectNear(p[1], {-1, 0, 0}, 1e-12);
}

TEST(Asf, ChainListedChildrenFirstIsOrderedParentsFirst) {
  // Bone i's parent is bone i + 1: every bone is listed before its parent
  // (ordering by passes over the bones took one pass per bone: quadratic,
  // over a minute for 300 000 bones).
  constexpr int kBones = 3000;
  std::string text =
      ":version 1.10\n:name T\n:units\n  length 1\n  angle deg\n:root\n"
      "   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n"
      "   orientation 0 0 0\n:bonedata\n";
  for (int i = 0; i < kBones; ++i)
    text += fmt::format(
        "  begin\n     id {}\n     name b{}\n     direction 0 1 0\n"
        "     length 1\n     axis 0 0 0 XYZ\n  end\n",
        i + 1, i);
  text += ":hierarchy\n  begin\n";
  text += fmt::format("    root b{}\n", kBones - 1);
  for (int i = kBones - 1; i > 0; --i)
    text += fmt::format("    b{} b{}\n", i, i - 1);
  text += "  end\n";
  auto asf = ParseAsf(TextFile::FromString("chain.asf", text));
  ASSERT_TRUE(asf.ok()) << asf.status().ToString();
  ASSERT_EQ(asf->bones.size(), static_cast<size_t>(kBones));
  for (int k = 0; k < kBones; ++k) {
    // Root's child first, then down the chain.
    EXPECT_EQ(asf->bones[static_cast<size_t>(k)].name,
              fmt::format("b{}", kBones - 1 - k));
    EXPECT_EQ(asf->bones[static_cast<size_t>(k)].parent, k - 1);
  }
  // The chain ends kBones units above the root.
  AmcFrame rest;
  rest.root.assign(6, 0.0);
  rest.bones.assign(asf->bones.size(), {});
  const auto points = AsfPointPositions(*asf, rest);
  ExpectNear(points.back(), {0, kBones, 0}, 1e-9);
}

TEST(Asf, BadSkeletonsAreNamed) {
  std::string no_hierarchy(testing::kOneBoneAsf);
  no_hierarchy.resize(no_hierarchy.find(":hierarchy"));
  auto a = ParseAsf(TextFile::FromString("t.asf", no_hierarchy));
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("no :hierarchy"));

  std::string bad_length(testing::kOneBoneAsf);
  bad_length.replace(bad_length.find("length 2"), 8, "length x");
  auto b = ParseAsf(TextFile::FromString("t.asf", bad_length));
  ASSERT_FALSE(b.ok());
  EXPECT_THAT(b.status().message(), HasSubstr("t.asf:15"));
}

}  // namespace
}  // namespace trimo
