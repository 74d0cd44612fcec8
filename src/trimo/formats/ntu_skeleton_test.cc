#include "trimo/formats/ntu_skeleton.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "trimo/formats/test_data.h"
#include "trimo/sim/scenario.h"
#include "trimo/skeleton/tracker_statistics.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

// Writes a file in the NTU RGB+D .skeleton layout (see data/README.md):
// frame 0 with one body, frame 1 with two, frame 2 with none. Joint j of
// body b sits at (0.01 j, 0.1 b, 3); joint 7 of body 0 is inferred.
std::string MakeNtuText(const std::string& eol) {
  std::ostringstream s;
  s << 3 << eol;
  const int bodies_per_frame[] = {1, 2, 0};
  for (int f = 0; f < 3; ++f) {
    s << bodies_per_frame[f] << eol;
    for (int b = 0; b < bodies_per_frame[f]; ++b) {
      s << (72057594037931101ull + static_cast<unsigned long long>(b))
        << " 0 1 1 1 1 0 0.1 -0.2 2" << eol;
      s << 25 << eol;
      for (int j = 0; j < 25; ++j) {
        const int state = (b == 0 && j == 7) ? 1 : 2;
        s << 0.01 * j << " " << 0.1 * b << " " << 3.0 + 0.001 * f
          << " 250.5 200.25 960.1 540.2 0.9 0.1 0.2 0.3 " << state << eol;
      }
    }
  }
  return s.str();
}

TEST(NtuSkeleton, ReadsFramesBodiesJointsAndStates) {
  for (const std::string eol : {"\n", "\r\n"}) {
    auto rec = ParseNtuSkeleton(
        TextFile::FromString("t.skeleton", MakeNtuText(eol)), SensorId{2});
    ASSERT_TRUE(rec.ok()) << rec.status().ToString();
    ASSERT_EQ(rec->frames.size(), 3u);
    EXPECT_EQ(rec->max_bodies, 2u);
    EXPECT_EQ(rec->frames[0].bodies.size(), 1u);
    EXPECT_EQ(rec->frames[1].bodies.size(), 2u);
    EXPECT_TRUE(rec->frames[2].bodies.empty());
    EXPECT_EQ(rec->frames[1].sensor_id, SensorId{2});
    // 30 Hz: frame 2 at 2/30 s.
    EXPECT_EQ(rec->frames[2].t_client_ns, 66'666'667);
    const Body& b1 = rec->frames[1].bodies[1];
    EXPECT_EQ(b1.tracking_id, 72057594037931102ull);
    EXPECT_EQ(b1.joints[24].position_in_sensor,
              Eigen::Vector3d(0.24, 0.1, 3.001));
    EXPECT_EQ(rec->frames[0].bodies[0].joints[7].state,
              TrackingState::kInferred);
    EXPECT_EQ(rec->frames[0].bodies[0].joints[8].state,
              TrackingState::kTracked);
  }
}

TEST(NtuSkeleton, SensorIdComesFromTheCameraInTheFileName) {
  NtuFileName n;
  ASSERT_TRUE(ParseNtuFileName("S001C003P008R002A059.skeleton", &n));
  EXPECT_EQ(n.setup, 1);
  EXPECT_EQ(n.camera, 3);
  EXPECT_EQ(n.performer, 8);
  EXPECT_EQ(n.replication, 2);
  EXPECT_EQ(n.action, 59);
  EXPECT_FALSE(ParseNtuFileName("walk.skeleton", &n));

  const auto dir = testing::TempDir("ntu");
  const auto path = dir / "S017C002P003R001A010.skeleton";
  std::ofstream(path, std::ios::binary) << MakeNtuText("\r\n");
  auto rec = ReadNtuSkeleton(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->frames[0].sensor_id, SensorId{2});
  std::filesystem::remove_all(dir);
}

TEST(NtuSkeleton, BadFilesNameLineAndExpectation) {
  const std::string good = MakeNtuText("\n");
  auto replace_line = [&](size_t line, const std::string& with) {
    std::istringstream in(good);
    std::string out, l;
    for (size_t i = 1; std::getline(in, l); ++i)
      out += (i == line ? with : l) + "\n";
    return out;
  };
  auto truncate_lines = [&](size_t keep) {
    std::istringstream in(good);
    std::string out, l;
    for (size_t i = 0; i < keep && std::getline(in, l); ++i) out += l + "\n";
    return out;
  };
  struct Case {
    std::string text, line, what;
  };
  const Case cases[] = {
      {truncate_lines(10), "t.skeleton:10",
       "file ends where joint 6 (WristLeft)"},
      {replace_line(4, "25 extra"), "t.skeleton:4", "joint count"},
      {replace_line(4, "24"), "t.skeleton:4", "24 joints, expected 25"},
      {replace_line(5, "0.0 nan 3 1 1 1 1 1 1 1 1 2"), "t.skeleton:5",
       "joint 0 (SpineBase) coordinate y is 'nan'"},
      {replace_line(6, "0.0 0 3 1 1 1 1 1 1 1 1 5"), "t.skeleton:6",
       "tracking state is '5'"},
      {replace_line(6, "0.0 0 3 1 1 1 1 1 1 1"), "t.skeleton:6",
       "expected joint 1 (SpineMid)"},
      {replace_line(2, "7"), "t.skeleton:2", "body count of frame 0"},
      {replace_line(1, "three"), "t.skeleton:1", "frame count"},
      {good + "1\n", "t.skeleton:", "unexpected content after the 3 frames"},
  };
  for (const Case& c : cases) {
    auto rec = ParseNtuSkeleton(TextFile::FromString("t.skeleton", c.text),
                                SensorId{1});
    ASSERT_FALSE(rec.ok()) << c.what;
    EXPECT_THAT(rec.status().message(), HasSubstr(c.line));
    EXPECT_THAT(rec.status().message(), HasSubstr(c.what));
  }
}

}  // namespace
}  // namespace trimo

namespace trimo {
namespace {

TEST(NtuSkeleton, ASimulatedStreamWrittenAndReadBackMeasuresIdentically) {
  // A simulated arm swing seen by one sensor of thesis3, with dropped
  // frames and Inferred joints, written in the NTU layout and read back.
  Scenario scenario;
  scenario.seconds = 20;
  scenario.seed = 3;
  scenario.people = {PersonScenario{"arm_swing"}};
  scenario.params.timing.drop_probability = 0.02;
  auto scene = BuildScene(scenario);
  ASSERT_TRUE(scene.ok()) << scene.status().ToString();
  auto rig = LoadRig("thesis3");
  ASSERT_TRUE(rig.ok());
  SensorSimulator sim(rig->sensors[1], scenario.params, scenario.seed);
  std::vector<SimulatedBodyFrame> simulated;
  sim.RunUntil(*scene, SecondsToNanos(scenario.seconds), &simulated);
  std::vector<BodyFrame> frames;
  frames.reserve(simulated.size());
  for (auto& f : simulated) frames.push_back(f.frame);
  ASSERT_LT(frames.size(), 600u);  // some were dropped

  const std::string text = FormatNtuSkeleton(frames, rig->sensors[1].camera);
  auto read =
      ParseNtuSkeleton(TextFile::FromString("s.skeleton", text), SensorId{2});
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  // Every frame slot of 30 Hz, the dropped ones empty.
  EXPECT_EQ(read->frames.size(), frames.back().sequence + 1);
  for (const BodyFrame& f : frames) {
    const BodyFrame& r = read->frames[f.sequence];
    ASSERT_EQ(r.bodies.size(), f.bodies.size());
    for (size_t b = 0; b < f.bodies.size(); ++b) {
      EXPECT_EQ(r.bodies[b].tracking_id, f.bodies[b].tracking_id);
      for (size_t j = 0; j < kJointCount; ++j) {
        EXPECT_EQ(r.bodies[b].joints[j].state, f.bodies[b].joints[j].state);
        EXPECT_EQ(r.bodies[b].joints[j].position_in_sensor,
                  f.bodies[b].joints[j].position_in_sensor);
      }
    }
  }
  const TrackerStatistics original = MeasureTrackerStream(frames);
  const TrackerStatistics again = MeasureTrackerStream(read->frames);
  for (size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(again.jitter[c].samples, original.jitter[c].samples);
    EXPECT_EQ(again.jitter[c].robust_m, original.jitter[c].robust_m);
    EXPECT_EQ(again.jitter[c].std_m, original.jitter[c].std_m);
    EXPECT_EQ(again.jitter[c].jump_share, original.jitter[c].jump_share);
  }
  EXPECT_EQ(again.bone_length_std_m, original.bone_length_std_m);
  EXPECT_EQ(again.inferred_share, original.inferred_share);
  EXPECT_GT(original.inferred_share, 0.0);
  EXPECT_GT(original.jitter[2].samples, 1000);
}

}  // namespace
}  // namespace trimo
