#include "trimo/formats/file_info.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "trimo/formats/recording.h"
#include "trimo/formats/test_data.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

TEST(FileInfo, DescribesEveryDataFile) {
  struct Expect {
    std::string file, kind;
    uint64_t frames;
    double rate_hz;
  };
  // Counts and rates from data/README.md.
  const Expect expected[] = {
      {"mocap/cmu/131_01.bvh", "bvh", 994, 120.0},
      {"mocap/cmu/35_01.amc", "asf_amc", 358, 120.0},
      {"opensim/subject01_walk1.trc", "trc", 151, 60.0},
  };
  for (const Expect& e : expected) {
    auto info = DescribeFile(testing::DataPath(e.file));
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    EXPECT_EQ(info->kind, e.kind);
    EXPECT_EQ(info->frames, e.frames);
    EXPECT_NEAR(info->rate_hz, e.rate_hz, 1e-3);
    EXPECT_NEAR(info->duration_s, (e.frames - 1) / e.rate_hz, 1e-3) << e.file;
    EXPECT_EQ(info->bodies, 1u);
  }
  auto asf = DescribeFile(testing::DataPath("mocap/cmu/35.asf"));
  ASSERT_TRUE(asf.ok());
  EXPECT_EQ(asf->joints, 30u);
}

TEST(FileInfo, DescribesARecording) {
  const auto dir = testing::TempDir("file_info");
  const auto path = dir / "session.dat";  // found by content, not name
  {
    auto w = RecordingWriter::Create(path, "t");
    ASSERT_TRUE(w.ok());
    for (int i = 0; i < 31; ++i) {
      wire::Envelope m;
      m.mutable_body_frame()->set_sensor_id(5);
      ASSERT_TRUE((*w)->Append(i * 33'333'333LL, 5, m).ok());
    }
  }
  auto info = DescribeFile(path);
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->kind, "recording");
  ASSERT_EQ(info->sensors.size(), 1u);
  EXPECT_EQ(info->sensors[0].id, 5u);
  EXPECT_EQ(info->sensors[0].frames, 31u);
  EXPECT_NEAR(info->duration_s, 30 * 0.033333333, 1e-6);
  EXPECT_NEAR(info->rate_hz, 30.0, 1e-3);
  std::filesystem::remove_all(dir);
}

TEST(FileInfo, UnknownAndMissingFilesAreNamed) {
  auto missing = DescribeFile("/nonexistent/a.bvh");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("/nonexistent/a.bvh"));
  const auto dir = testing::TempDir("file_info_unknown");
  std::ofstream(dir / "notes.txt") << "hello\n";
  auto unknown = DescribeFile(dir / "notes.txt");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.status().message(),
              HasSubstr("unknown file kind '.txt'"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trimo
