#include "trimo/sim/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "trimo/formats/recording.h"
#include "trimo/formats/test_data.h"
#include "trimo/sim/simulation_writer.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

std::string ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Scenario, ParsesEveryGroup) {
  auto s = ParseScenario(R"({
    "seconds": 3, "seed": 9, "rig": "ring8",
    "people": [{"motion": "arm_swing", "position_xz": [0.5, -0.2], "heading_deg": 90},
               {"motion": "static", "enter_s": 1, "leave_s": 2}],
    "wand": {"waved": true},
    "depth": {"every_n_frames": 15, "clutter": false},
    "params": {"skeleton": {"jitter_sigma_m": [0.004, 0.006, 0.01], "behind_angle_deg": 110},
               "timing": {"drop_probability": 0.01},
               "clock": {"drift_sigma_ppm": 30},
               "network": {"delay_s": 0.003},
               "depth_noise": {"lateral_sigma_px": 1.0}}
  })",
                         "s.json");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->seconds, 3);
  EXPECT_EQ(s->seed, 9u);
  EXPECT_EQ(s->rig, "ring8");
  ASSERT_EQ(s->people.size(), 2u);
  EXPECT_EQ(s->people[0].position_xz, Eigen::Vector2d(0.5, -0.2));
  EXPECT_EQ(s->people[1].leave_s, 2);
  EXPECT_TRUE(s->wand->waved);
  EXPECT_EQ(s->depth.every_n_frames, 15);
  EXPECT_FALSE(s->depth.clutter);
  EXPECT_EQ(s->params.skeleton.jitter_sigma_m[2], 0.01);
  EXPECT_NEAR(s->params.skeleton.behind_angle_rad, 110 * M_PI / 180, 1e-12);
  EXPECT_EQ(s->params.timing.drop_probability, 0.01);
  EXPECT_EQ(s->params.clock.drift_sigma_ppm, 30);
  EXPECT_EQ(s->params.network.delay_s, 0.003);
  EXPECT_EQ(s->params.depth.lateral_sigma_px, 1.0);
}

TEST(Scenario, ErrorsNameTheKey) {
  struct Case {
    std::string json, what;
  };
  const Case cases[] = {
      {"{", "s.json: not valid JSON"},
      // A number too large for a double is nlohmann's out_of_range, not a
      // parse_error: still a malformed file.
      {R"({"seconds": 88888888888888e888})", "s.json: not valid JSON"},
      {R"({"seconds": "ten"})", "s.json: seconds: expected a number"},
      {R"({"secnds": 10})", "s.json: secnds: unknown key"},
      {R"({"people": [{"motion": "arm_swing", "heading": 3}]})",
       "people[0].heading: unknown key"},
      {R"({"params": {"timing": {"drop_probability": 2}}})",
       "timing: option drop_probability is 2, not in [0, 1)"},
      {R"({"params": {"skeleton": {"jitter_sigma_m": [1, 2]}}})",
       "jitter_sigma_m: expected an array of 3"},
      {R"({"seconds": -1})", "option seconds is -1, not in (0, 86400]"},
      {R"({"people": [{"motion": "arm_swing", "enter_s": 5, "leave_s": 2}]})",
       "option people[0].leave_s is 2, not in (5, inf)"},
      {R"({"people": []})", "at least one person"},
  };
  for (const Case& c : cases) {
    auto s = ParseScenario(c.json, "s.json");
    ASSERT_FALSE(s.ok()) << c.json;
    EXPECT_THAT(s.status().message(), HasSubstr(c.what)) << c.json;
  }
}

TEST(Scenario, RigFilesAndPresets) {
  auto preset = LoadRig("thesis4");
  ASSERT_TRUE(preset.ok());
  EXPECT_EQ(preset->sensors.size(), 4u);
  for (const auto& s : preset->sensors) {
    EXPECT_NEAR(Eigen::Vector2d(s.position().x(), s.position().z()).norm(), 2.0,
                1e-12);
    EXPECT_NEAR(s.position().y(), 1.0, 1e-12);
  }
  EXPECT_EQ(LoadRig("ring16")->sensors.size(), 16u);
  EXPECT_THAT(LoadRig("ring0").status().message(), HasSubstr("unknown rig"));

  const auto dir = testing::TempDir("rig");
  std::ofstream(dir / "lab.json") << R"({"sensors": [
      {"id": 3, "position": [2, 1.2, 0], "look_at": [0, 1, 0]},
      {"id": 7, "position": [0, 2.2, 2], "roll_deg": 5}]})";
  auto rig = LoadRig((dir / "lab.json").string());
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  ASSERT_EQ(rig->sensors.size(), 2u);
  EXPECT_EQ(rig->sensors[1].id, 7u);
  // The lens of sensor 3 points at its look_at.
  const Eigen::Vector3d target =
      rig->sensors[0].world_from_sensor.Inverse() * Eigen::Vector3d(0, 1, 0);
  EXPECT_NEAR(target.x(), 0, 1e-12);
  EXPECT_NEAR(target.y(), 0, 1e-12);
  std::ofstream(dir / "bad.json")
      << R"({"sensors": [{"id": 1, "position": [0, 1, 2]}, {"id": 1, "position": [1, 1, 2]}]})";
  EXPECT_THAT(LoadRig((dir / "bad.json").string()).status().message(),
              HasSubstr("used twice"));
  std::filesystem::remove_all(dir);
}

// An Azure Kinect rig: its depth camera (640 x 576, the narrow unbinned
// mode) and range (3.86 m) on a preset's sensors, its tracker's errors as
// the start that "params" change.
TEST(Scenario, SensorModels) {
  auto s = ParseScenario(
      R"({"rig": "thesis3", "sensor_model": "azure_kinect",
          "params": {"skeleton": {"jitter_tail_scale": 7}}})",
      "a.json");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->sensor_model, SensorModel::kAzureKinect);
  EXPECT_EQ(s->params.skeleton.jitter_tail_scale, 7);
  // More trunk jitter than Kinect v2's, less at the hands.
  const SkeletonErrorParams kinect;
  EXPECT_GT(s->params.skeleton.jitter_sigma_m[0], kinect.jitter_sigma_m[0]);
  EXPECT_LT(s->params.skeleton.jitter_sigma_m[2], kinect.jitter_sigma_m[2]);
  auto rig = RigOf(*s);
  ASSERT_TRUE(rig.ok());
  for (const VirtualSensor& v : rig->sensors) {
    EXPECT_EQ(v.model, SensorModel::kAzureKinect);
    EXPECT_EQ(v.camera.width, 640);
    EXPECT_EQ(v.camera.height, 576);
    EXPECT_DOUBLE_EQ(v.max_range_m, 3.86);
  }
  auto bad = ParseScenario(R"({"sensor_model": "kinect_v1"})", "b.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              ::testing::HasSubstr("sensor_model: expected kinect_v2 or "
                                   "azure_kinect"));
}

TEST(Scenario, MotionsFromNamesAndMocapFiles) {
  auto walk = LoadMotion(testing::DataPath("mocap/cmu/35_01.amc").string());
  ASSERT_TRUE(walk.ok()) << walk.status().ToString();
  // A CMU walk, normalized: starts at the origin's side, heads +z, feet on
  // the floor, about 1.5-1.7 m head to foot.
  const JointPositions first = (*walk)->PoseAt(0);
  EXPECT_LT(first[0].z(), -0.5);
  EXPECT_GT((*walk)->PoseAt((*walk)->PeriodSeconds() / 2 - 0.01)[0].z(), 0.5);
  EXPECT_GT(HeadToFootHeight(first), 1.4);
  EXPECT_LT(HeadToFootHeight(first), 1.8);
  EXPECT_TRUE(
      LoadMotion(testing::DataPath("mocap/cmu/131_01.bvh").string()).ok());
  EXPECT_TRUE(LoadMotion("arm_swing").ok());
  EXPECT_THAT(LoadMotion("dance").status().message(),
              HasSubstr("unknown motion 'dance'"));
}

TEST(Simulation, SameSeedSameBytesAndGroundTruthIsRecorded) {
  const auto dir = testing::TempDir("simulation");
  Scenario s;
  s.seconds = 2.5;
  s.seed = 5;
  s.people = {
      PersonScenario{testing::DataPath("mocap/cmu/35_01.amc").string()}};
  s.depth.every_n_frames = 30;
  s.wand = WandSpec();
  auto a = WriteSimulation(s, dir / "a.trec", false);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b = WriteSimulation(s, dir / "b.trec", false);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(ReadBytes(dir / "a.trec"), ReadBytes(dir / "b.trec"));
  s.seed = 6;
  ASSERT_TRUE(WriteSimulation(s, dir / "c.trec", false).ok());
  EXPECT_NE(ReadBytes(dir / "a.trec"), ReadBytes(dir / "c.trec"));

  auto contents = ReadRecording(dir / "a.trec");
  ASSERT_TRUE(contents.ok());
  EXPECT_TRUE(contents->tail_problem.empty());
  const RecordingSummary sum = Summarize(*contents);
  EXPECT_EQ(sum.sensor_truths, 4u);
  // 120 Hz ground truth over 2.5 s.
  EXPECT_EQ(sum.ground_truth_frames, 300u);
  ASSERT_EQ(sum.body_frames_by_sensor.size(), 4u);
  for (const auto& [id, n] : sum.body_frames_by_sensor) {
    EXPECT_NEAR(static_cast<double>(n), 75.0, 4.0)
        << id;  // 30 Hz, a few dropped
    EXPECT_GE(sum.depth_frames_by_sensor.at(id), 2u);
  }
  // Records are in server time order.
  for (size_t i = 1; i < contents->entries.size(); ++i) {
    EXPECT_GE(contents->entries[i].t_server_ns(),
              contents->entries[i - 1].t_server_ns());
  }
  // Refuses to overwrite unless asked.
  EXPECT_EQ(WriteSimulation(s, dir / "a.trec", false).status().code(),
            StatusCode::kAlreadyExists);
  EXPECT_TRUE(WriteSimulation(s, dir / "a.trec", true).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trimo
