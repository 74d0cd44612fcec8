#include "trimo/formats/trc.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "trimo/formats/test_data.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

TEST(Trc, ReadsOpenSimGaitExample) {
  auto trc = ReadTrc(testing::DataPath("opensim/subject01_walk1.trc"));
  ASSERT_TRUE(trc.ok()) << trc.status().ToString();
  // Header: 60 Hz, 151 frames, 41 markers, mm.
  EXPECT_EQ(trc->data_rate_hz, 60.0);
  EXPECT_EQ(trc->frame_count(), 151u);
  EXPECT_EQ(trc->markers.size(), 41u);
  EXPECT_EQ(trc->units, "mm");
  EXPECT_EQ(trc->markers[0], "R.ASIS");
  EXPECT_EQ(trc->markers[2], "V.Sacral");
  // Row 1 of the file: R.ASIS at 617.24762 1055.27502 170.78198 mm.
  EXPECT_NEAR(trc->positions_m[0][0].x(), 0.61724762, 1e-12);
  EXPECT_NEAR(trc->positions_m[0][0].y(), 1.05527502, 1e-12);
  EXPECT_NEAR(trc->positions_m[0][0].z(), 0.17078198, 1e-12);
  // Row 151 at 2.5 s; the stray cells below it are not rows.
  EXPECT_EQ(trc->frame_numbers.back(), 151);
  EXPECT_DOUBLE_EQ(trc->times_s.back(), 2.5);
  EXPECT_NEAR(trc->positions_m[150][0].x(), 0.59761365, 1e-12);
}

constexpr char kHead[] =
    "PathFileType\t4\t(X/Y/Z)\tt.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
    "100\t100\t2\t2\tm\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n";

TEST(Trc, MissingMarkersAreNaN) {
  auto trc = ParseTrc(TextFile::FromString(
      "t.trc",
      std::string(kHead) + "1\t0\t1\t2\t3\t\t\t\n2\t0.01\t1\t2\t3\t4\t5\t6\n"));
  ASSERT_TRUE(trc.ok()) << trc.status().ToString();
  EXPECT_TRUE(std::isnan(trc->positions_m[0][1].x()));
  EXPECT_EQ(trc->positions_m[1][1], Eigen::Vector3d(4, 5, 6));
}

TEST(Trc, BadFilesNameLineAndExpectation) {
  struct Case {
    std::string text, line, what;
  };
  const std::string head(kHead);
  const Case cases[] = {
      {head + "1\t0\t1\t2\t3\t4\t5\t6\n", "t.trc:7",
       "ends after 1 of 2 frames"},
      {head + "1\t0\t1\tx\t3\t4\t5\t6\n2\t0\t1\t2\t3\t4\t5\t6\n", "t.trc:7",
       "marker 1 (A) Y is 'x'"},
      {head + "1\t0\t1\t2\t\t4\t5\t6\n2\t0\t1\t2\t3\t4\t5\t6\n", "t.trc:7",
       "has 2 of 3"},
      {head + "one\t0\n", "t.trc:7", "expected frame 1"},
      {"PathFileType\t4\nDataRate\tNumFrames\tNumMarkers\tUnits\n60\t1\t1\tfurl"
       "ongs\n"
       "Frame#\tTime\tA\n\n",
       "t.trc:3", "Units is 'furlongs'"},
      {"Hello\n\n\n\n\n", "t.trc:1", "PathFileType"},
  };
  for (const Case& c : cases) {
    auto trc = ParseTrc(TextFile::FromString("t.trc", c.text));
    ASSERT_FALSE(trc.ok()) << c.what;
    EXPECT_THAT(trc.status().message(), HasSubstr(c.line));
    EXPECT_THAT(trc.status().message(), HasSubstr(c.what));
  }
}

}  // namespace
}  // namespace trimo
