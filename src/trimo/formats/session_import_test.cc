#include "trimo/formats/session_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "trimo/formats/k4abt_json.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/recording.h"
#include "trimo/formats/recording_clocks.h"
#include "trimo/formats/test_data.h"
#include "trimo/sim/test_scenes.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Two sensors of thesis4 watching a walker come and go for 30 s.
testing::SimulatedSensors Walk() {
  Scenario sc;
  sc.seconds = 30;
  sc.seed = 7;
  sc.people[0].motion = testing::DataPath("mocap/cmu/131_01.bvh").string();
  sc.people[0].enter_s = 2;
  sc.people[0].leave_s = 25;
  auto sim = testing::SimulateSensors(sc, {1, 2});
  EXPECT_TRUE(sim.ok()) << sim.status().message();
  return *sim;
}

// The frames as a body tracker's file stamps them: the client's clock
// (`shared`: the true time), 10 s up so that none is negative.
std::vector<BodyFrame> Stamped(const std::vector<SimulatedBodyFrame>& frames,
                               bool shared) {
  std::vector<BodyFrame> out;
  for (const SimulatedBodyFrame& f : frames) {
    out.push_back(f.frame);
    out.back().t_client_ns =
        SecondsToNanos(10) + (shared ? f.t_true_ns : f.frame.t_client_ns);
  }
  return out;
}

class SessionImportTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::TempDir("session_import"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SessionImportTest, TellsTheFormatsApartByContent) {
  const testing::SimulatedSensors sim = Walk();
  const std::vector<BodyFrame> frames = Stamped(sim.frames.at(1), false);
  WriteText(dir_ / "a.txt", FormatK4abtJson(frames, "a.mkv"));
  WriteText(dir_ / "b.txt", FormatBodyCsv(frames));
  WriteText(dir_ / "c.txt", FormatNtuSkeleton(frames));
  WriteText(dir_ / "d.txt", "hello, world\n");
  for (auto [file, format] :
       {std::pair{"a.txt", "k4abt_json"}, std::pair{"b.txt", "csv"},
        std::pair{"c.txt", "ntu_skeleton"}}) {
    auto t = ReadSensorTrack(dir_ / file, {}, SensorId{5});
    ASSERT_TRUE(t.ok()) << file << ": " << t.status().message();
    EXPECT_EQ(t->format, format);
    EXPECT_EQ(t->frames.front().sensor_id.value, 5u);
    EXPECT_GT(t->frames.size(), 800u);
  }
  auto garbage = ReadSensorTrack(dir_ / "d.txt", {}, SensorId{1});
  ASSERT_FALSE(garbage.ok());
  EXPECT_THAT(garbage.status().message(),
              HasSubstr("d.txt: not a format trimo imports"));
  auto rec = RecordingWriter::Create(dir_ / "r.trec", "test");
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE((*rec)->Close().ok());
  auto recording = ReadSensorTrack(dir_ / "r.trec", {}, SensorId{1});
  ASSERT_FALSE(recording.ok());
  EXPECT_THAT(recording.status().message(),
              HasSubstr("is a trimo recording already"));
}

TEST_F(SessionImportTest, ASharedClockKeepsTheStampsAndTheFramesInOrder) {
  const testing::SimulatedSensors sim = Walk();
  WriteText(dir_ / "1.json",
            FormatK4abtJson(Stamped(sim.frames.at(1), true), "1.mkv"));
  WriteText(dir_ / "2.csv", FormatBodyCsv(Stamped(sim.frames.at(2), true)));
  SessionImportOptions options;
  options.shared_clock = true;
  auto s = ImportSession({dir_ / "1.json", dir_ / "2.csv"}, dir_ / "out.trec",
                         options);
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->sensors.size(), 2u);
  EXPECT_EQ(s->sensors[1].clock, "shared");
  EXPECT_EQ(s->sensors[1].offset_ns, 0);
  EXPECT_EQ(s->sensors[0].frames, sim.frames.at(1).size());
  auto rec = ReadRecording(dir_ / "out.trec");
  ASSERT_TRUE(rec.ok());
  EXPECT_TRUE(rec->tail_problem.empty());
  int handshakes = 0, clocks = 0;
  uint64_t frames = 0;
  int64_t last = INT64_MIN;
  for (const wire::RecordEntry& e : rec->entries) {
    handshakes += e.has_message() && e.message().has_handshake();
    clocks += e.has_sensor_clock();
    if (e.has_message() && e.message().has_body_frame()) {
      ++frames;
      EXPECT_GE(e.t_server_ns(), last);
      last = e.t_server_ns();
    }
  }
  EXPECT_EQ(handshakes, 2);
  EXPECT_EQ(clocks, 2);
  EXPECT_EQ(frames, sim.frames.at(1).size() + sim.frames.at(2).size());
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out.trec.part"));
}

// The offsets the motion gives, against the simulated clocks: within
// 10 ms (a third of a frame), in the recording the import wrote.
TEST_F(SessionImportTest, FindsEachFilesClockFromTheMotion) {
  const testing::SimulatedSensors sim = Walk();
  WriteText(dir_ / "1.json",
            FormatK4abtJson(Stamped(sim.frames.at(1), false), "1.mkv"));
  WriteText(dir_ / "2.json",
            FormatK4abtJson(Stamped(sim.frames.at(2), false), "2.mkv"));
  auto s =
      ImportSession({dir_ / "1.json", dir_ / "2.json"}, dir_ / "out.trec", {});
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->sensors[1].clock, "motion");
  const double true_offset_s =
      NanosToSeconds(sim.clocks.at(1).offset_ns - sim.clocks.at(2).offset_ns);
  EXPECT_NEAR(NanosToSeconds(s->sensors[1].offset_ns), true_offset_s, 0.010);
  auto rec = ReadRecording(dir_ / "out.trec");
  ASSERT_TRUE(rec.ok());
  RecordingClocks clocks;
  for (const wire::RecordEntry& e : rec->entries) clocks.Add(e);
  EXPECT_EQ(clocks.ToRecordingTime(2, 1'000), 1'000 + s->sensors[1].offset_ns);
  EXPECT_EQ(clocks.ToRecordingTime(1, 1'000), 1'000);
}

// An offset known otherwise is taken as it is, where the motion would
// have been asked; one for the reference or a sensor not imported is
// refused.
TEST_F(SessionImportTest, TakesAGivenOffset) {
  const testing::SimulatedSensors sim = Walk();
  WriteText(dir_ / "1.csv", FormatBodyCsv(Stamped(sim.frames.at(1), false)));
  WriteText(dir_ / "2.csv", FormatBodyCsv(Stamped(sim.frames.at(2), false)));
  SessionImportOptions options;
  options.given_offsets_ns[2] = -1'234'567'891;
  auto s = ImportSession({dir_ / "1.csv", dir_ / "2.csv"}, dir_ / "out.trec",
                         options);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->sensors[1].clock, "given");
  EXPECT_EQ(s->sensors[1].offset_ns, -1'234'567'891);
  for (uint32_t bad : {1u, 3u}) {
    SessionImportOptions wrong;
    wrong.given_offsets_ns[bad] = 0;
    wrong.overwrite = true;
    auto w = ImportSession({dir_ / "1.csv", dir_ / "2.csv"}, dir_ / "out.trec",
                           wrong);
    ASSERT_FALSE(w.ok());
    EXPECT_THAT(w.status().message(), HasSubstr("are 2 to 2"));
  }
}

TEST_F(SessionImportTest, BadSessionsAreRefusedAndLeaveNothing) {
  const testing::SimulatedSensors sim = Walk();
  const std::vector<BodyFrame> one = Stamped(sim.frames.at(1), true);
  std::vector<BodyFrame> later = Stamped(sim.frames.at(2), true);
  for (BodyFrame& f : later) f.t_client_ns += SecondsToNanos(3600);
  std::vector<BodyFrame> nobody = one;
  for (BodyFrame& f : nobody) f.bodies.clear();
  WriteText(dir_ / "one.csv", FormatBodyCsv(one));
  WriteText(dir_ / "copy.csv", FormatBodyCsv(one));
  WriteText(dir_ / "later.csv", FormatBodyCsv(later));
  WriteText(dir_ / "nobody.csv", FormatBodyCsv(nobody));
  WriteText(dir_ / "cut.json", FormatK4abtJson(one, "x.mkv").substr(0, 5000));
  SessionImportOptions shared;
  shared.shared_clock = true;
  struct Case {
    std::vector<std::string> files;
    bool shared_clock;
    std::string want;
  };
  const std::vector<Case> cases = {
      {{"one.csv", "copy.csv"}, true, "are of one device (the same frames)"},
      {{"one.csv", "later.csv"},
       true,
       "do not overlap in time on their shared clock"},
      {{"one.csv", "later.csv"}, false, "cannot overlap"},
      {{"one.csv", "nobody.csv"}, true, "nobody.csv: no frame has a body"},
      {{"one.csv", "cut.json"}, true, "cut.json: not valid JSON"},
      {{"one.csv", "missing.csv"}, true, "cannot open"},
  };
  for (const Case& c : cases) {
    std::vector<std::filesystem::path> files;
    for (const std::string& f : c.files) files.push_back(dir_ / f);
    SessionImportOptions options;
    options.shared_clock = c.shared_clock;
    auto s = ImportSession(files, dir_ / "out.trec", options);
    ASSERT_FALSE(s.ok()) << c.want;
    EXPECT_THAT(s.status().message(), HasSubstr(c.want));
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out.trec")) << c.want;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out.trec.part")) << c.want;
  }
  // An output that exists is kept unless told.
  WriteText(dir_ / "out.trec", "keep");
  auto s = ImportSession({dir_ / "one.csv"}, dir_ / "out.trec", shared);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kAlreadyExists);
}

}  // namespace
}  // namespace trimo
