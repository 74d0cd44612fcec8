#include <gtest/gtest.h>

#include "trimo/eval/evals.h"

namespace trimo {
namespace {

// The simulator's default error models against the figures measured on
// real Kinect v2 and Azure Kinect recordings (eval/realism_eval.cc): every
// reference session's every sensor stream within its model's targets, and
// the Azure Kinect pair's views as far apart as the real pair's. (The
// Kinect v2 pair's views disagree more than NTU RGB+D's: docs/simulator.md.)
TEST(EvalRealism, DefaultModelMatchesRealKinectStatistics) {
  EvalOptions options;
  options.seconds = 60;
  auto table = EvalRealism(options);
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  int measured = 0, pairs = 0;
  for (const nlohmann::json& row : table->rows) {
    // (Read as strings: GCC 12 at -O3 warns falsely about comparing the
    // json values with literals.)
    const std::string sensor = row.at("sensor").get<std::string>();
    const std::string source = row.at("source").get<std::string>();
    const std::string verdict = row.at("verdict").get<std::string>();
    if (sensor == "-") continue;  // the real reference rows
    if (sensor.rfind("pair", 0) == 0) {
      if (source.find("Azure") != std::string::npos) {
        ++pairs;
        EXPECT_EQ(verdict, "ok (Azure Kinect)") << row.dump();
      }
      continue;
    }
    ++measured;
    EXPECT_EQ(verdict, source.find("Azure") != std::string::npos
                           ? "ok (Azure Kinect)"
                           : "ok")
        << row.dump();
  }
  EXPECT_EQ(measured, 3 + 4 + 3 + 4 + 2 + 2 + 2);
  EXPECT_EQ(pairs, 2);
}

TEST(EvalRealism, TargetsFollowTheRealRanges) {
  // Trunk robust jitter 0.2-0.3 mm: a factor 1.5 either way.
  const RealismTarget t = RealismTargetFor("trunk_robust_m");
  EXPECT_DOUBLE_EQ(t.low, 0.0002 / 1.5);
  EXPECT_DOUBLE_EQ(t.high, 0.0003 * 1.5);
  // Extremity jumps 0.3-1.5 %: a factor 2.
  const RealismTarget e = RealismTargetFor("extremity_jumps");
  EXPECT_DOUBLE_EQ(e.low, 0.0015);
  EXPECT_DOUBLE_EQ(e.high, 0.03);
  // Trunk jumps 0 %: at most 0.2 percentage points.
  const RealismTarget z = RealismTargetFor("trunk_jumps");
  EXPECT_DOUBLE_EQ(z.low, 0);
  EXPECT_DOUBLE_EQ(z.high, 0.002);
}

TEST(EvalRealism, NamesWhatIsWrongWithAFile) {
  EvalOptions options;
  options.files = {"/nonexistent/a.skeleton"};
  auto table = EvalRealism(options);
  ASSERT_FALSE(table.ok());
  EXPECT_NE(table.status().message().find("/nonexistent/a.skeleton"),
            std::string::npos);
}

}  // namespace
}  // namespace trimo
