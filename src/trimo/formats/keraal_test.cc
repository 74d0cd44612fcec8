#include "trimo/formats/keraal.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace trimo {
namespace {

using ::testing::HasSubstr;

// One Kinect line: joint j at (j, 2j, 3j) cm, the spine base at the
// origin (not given), each orientation the identity.
std::string KinectLine() {
  std::string s;
  for (int j = 0; j < kJointCount; ++j)
    s += fmt::format("{} {} {} 0 0 0 1 ", 0.01 * j, 0.02 * j, 0.03 * j);
  return s + "\r\n";
}

// One marker line: cluster c at (c, 0, 1000) mm, turned 90 degrees about
// z, cluster 16 not seen (a zero quaternion).
std::string MarkerLine() {
  std::string s;
  const double h = std::sqrt(0.5);
  for (int c = 0; c < kKeraalClusters; ++c) {
    if (c == 16) {
      s += "0 0 0 0 0 0 0 ";
    } else {
      s += fmt::format("{} 0 1000 0 0 {} {} ", c, h, h);
    }
  }
  return s + "\r\n";
}

TEST(KeraalTest, ReadsBothLayouts) {
  const TextFile kinect =
      TextFile::FromString("k.txt", KinectLine() + KinectLine());
  ASSERT_EQ(*KeraalLayoutOf(kinect), KeraalLayout::kKinect);
  auto k = ParseKeraalKinect(kinect);
  ASSERT_TRUE(k.ok()) << k.status().message();
  ASSERT_EQ(k->size(), 2u);
  EXPECT_FALSE((*k)[0][Index(JointType::kSpineBase)].has_value());
  ASSERT_TRUE((*k)[1][Index(JointType::kHead)].has_value());
  EXPECT_NEAR((*k)[1][Index(JointType::kHead)]->z(), 0.09, 1e-12);

  const TextFile markers = TextFile::FromString("m.txt", MarkerLine());
  ASSERT_EQ(*KeraalLayoutOf(markers), KeraalLayout::kMarkers);
  auto m = ParseKeraalMarkers(markers);
  ASSERT_TRUE(m.ok()) << m.status().message();
  ASSERT_EQ(m->size(), 1u);
  const KeraalClusterPose& chest =
      (*m)[0][static_cast<size_t>(KeraalCluster::kChest)];
  ASSERT_TRUE(chest.valid);
  EXPECT_NEAR(chest.position_m.x(), 0.004, 1e-12);
  EXPECT_NEAR(chest.position_m.z(), 1.0, 1e-12);
  // x y z w in the file: 90 degrees about z takes x to y.
  EXPECT_NEAR((chest.rotation * Eigen::Vector3d::UnitX()).y(), 1, 1e-12);
  EXPECT_FALSE((*m)[0][16].valid);
}

TEST(KeraalTest, BadLinesAreNamed) {
  std::string line = KinectLine();
  const TextFile short_line = TextFile::FromString(
      "k.txt", KinectLine() + line.substr(0, line.rfind(" 1 ")) + "\n");
  auto k = ParseKeraalKinect(short_line);
  ASSERT_FALSE(k.ok());
  EXPECT_THAT(k.status().message(), HasSubstr("k.txt:2"));
  EXPECT_THAT(k.status().message(), HasSubstr("174 numbers"));

  line = KinectLine();
  line.replace(line.find("0 0 0 1"), 1, "nan");
  auto n = ParseKeraalKinect(TextFile::FromString("k.txt", line));
  ASSERT_FALSE(n.ok());
  EXPECT_THAT(n.status().message(), HasSubstr("not a finite number"));

  std::string bad = MarkerLine();
  bad.replace(bad.find(" 1000 0 0 "), 10, " 1000 0 3 ");
  auto q = ParseKeraalMarkers(TextFile::FromString("m.txt", bad));
  ASSERT_FALSE(q.ok());
  EXPECT_THAT(q.status().message(), HasSubstr("norm"));

  auto empty = ParseKeraalMarkers(TextFile::FromString("m.txt", "\r\n"));
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("no frames"));
  auto other = KeraalLayoutOf(TextFile::FromString("x.txt", "1 2 3\n"));
  ASSERT_FALSE(other.ok());
  EXPECT_THAT(other.status().message(), HasSubstr("not a KERAAL file"));
}

}  // namespace
}  // namespace trimo
