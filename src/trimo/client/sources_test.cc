#include "trimo/client/sources.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "trimo/sim/simulation_writer.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

std::string TwentyFiveJoints(int state) {
  // Appended piece by piece: GCC 12 at -O3 warns falsely (-Wrestrict) on
  // a chain of std::string temporaries joined with +.
  std::string s;
  for (int k = 0; k < kJointCount; ++k) {
    if (k > 0) s.append(",");
    s.append("[0.1, ");
    s.append(std::to_string(0.05 * k));
    s.append(", 2.0, ");
    s.append(std::to_string(state));
    s.append("]");
  }
  return s;
}

TEST(StdinSourceTest, ParsesAFrameAndNamesWhatIsWrong) {
  auto f = StdinSource::ParseLine(
      R"({"t_s": 1.5, "bodies": [{"tracking_id": 7, "joints": [)" +
          TwentyFiveJoints(2) + "]}]}",
      3);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->sensor_id.value, 3u);
  EXPECT_EQ(f->t_client_ns, 1'500'000'000);
  ASSERT_EQ(f->bodies.size(), 1u);
  EXPECT_EQ(f->bodies[0].tracking_id, 7u);
  EXPECT_DOUBLE_EQ(f->bodies[0].joints[2].position_in_sensor.y(), 0.1);
  EXPECT_EQ(f->bodies[0].joints[24].state, TrackingState::kTracked);

  auto bad_json = StdinSource::ParseLine("{not json", 1);
  ASSERT_FALSE(bad_json.ok());
  EXPECT_NE(bad_json.status().message().find("not JSON"), std::string::npos);
  auto few =
      StdinSource::ParseLine(R"({"bodies": [{"joints": [[0,0,1,2]]}]})", 1);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.status().message().find("1 joints, not 25"), std::string::npos);
  auto state = StdinSource::ParseLine(
      R"({"bodies": [{"joints": [)" + TwentyFiveJoints(5) + "]}]}", 1);
  ASSERT_FALSE(state.ok());
  EXPECT_NE(state.status().message().find("SpineBase"), std::string::npos)
      << state.status().message();
  auto nan = StdinSource::ParseLine(
      R"({"bodies": [{"joints": [[NaN, 0, 1, 2]]}]})", 1);
  EXPECT_FALSE(nan.ok());
}

TEST(FileSourceTest, ReplaysOneSensorAtItsPaceTimesTheSpeed) {
  const auto dir =
      std::filesystem::temp_directory_path() / "trimo_sources_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "sim.trec";
  Scenario scenario;
  scenario.rig = "thesis3";
  scenario.seconds = 2;
  scenario.people = {PersonScenario{"static"}};
  ASSERT_TRUE(WriteSimulation(scenario, path, true).ok());
  auto missing = FileSource::FromRecording(path, 9, 1);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no body frames of sensor 9"),
            std::string::npos);
  auto source = FileSource::FromRecording(path, 2, 4.0);
  ASSERT_TRUE(source.ok()) << source.status().message();
  FileSource& s = **source;
  s.OnConnected(0, 1'000'000'000);
  std::vector<wire::Envelope> out;
  // Two seconds of frames at 4x: all of them due within half a second.
  s.TakeDue(1'000'000'000 + 400'000'000, &out);
  const size_t early = out.size();
  EXPECT_GT(early, 40u);
  s.TakeDue(1'000'000'000 + 600'000'000, &out);
  EXPECT_TRUE(s.Done());
  EXPECT_GT(out.size(), 55u);  // ~60 frames at 30 Hz, a few dropped
  for (const auto& m : out) EXPECT_EQ(m.body_frame().sensor_id(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(SimSourceTest, StreamsFramesAndFindsTheWandWhenCalibrating) {
  SimSourceOptions o;
  o.rig = "thesis4";
  o.sensor_index = 1;
  o.seconds = 4;
  auto bad = o;
  bad.sensor_index = 7;
  EXPECT_FALSE(SimSource::Create(bad).ok());
  auto source = SimSource::Create(o);
  ASSERT_TRUE(source.ok()) << source.status().message();
  SimSource& s = **source;
  wire::Handshake hello;
  s.Describe(&hello);
  EXPECT_TRUE(hello.sensor().has_simulated_truth());
  const int64_t start = 5'000'000'000;
  s.OnConnected(start, start);
  wire::Command calibrate;
  calibrate.set_kind(wire::Command::START_CALIBRATION);
  calibrate.set_t_session_ns(0);
  calibrate.set_duration_s(3.5);
  s.OnCommand(calibrate, start);
  std::vector<wire::Envelope> out;
  int found = 0, bodies = 0;
  for (int64_t t = start; t < start + SecondsToNanos(3.5); t += 10'000'000) {
    out.clear();
    s.TakeDue(t, &out);
    for (const auto& m : out) {
      if (m.has_body_frame()) ++bodies;
      if (m.has_wand_observation() && m.wand_observation().found()) ++found;
    }
  }
  // 30 Hz body frames; 15 Hz depth frames, the wand in view from 1 s.
  EXPECT_GT(bodies, 90);
  EXPECT_GT(found, 20);
}

}  // namespace
}  // namespace trimo
