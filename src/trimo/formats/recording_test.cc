#include "trimo/formats/recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "trimo/formats/test_data.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

wire::Envelope BodyFrameMessage(uint32_t sensor, uint64_t seq, int bodies) {
  wire::Envelope m;
  wire::BodyFrame* f = m.mutable_body_frame();
  f->set_sensor_id(sensor);
  f->set_sequence(seq);
  f->set_t_client_ns(static_cast<int64_t>(seq) * 33'333'333);
  for (int b = 0; b < bodies; ++b) {
    wire::Body* body = f->add_bodies();
    body->set_tracking_id(static_cast<uint64_t>(b));
    for (int j = 0; j < 25; ++j) body->add_joints()->set_state(wire::TRACKED);
  }
  return m;
}

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::TempDir("recording"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Two sensors, 10 body frames each, 1 s apart in server time, one depth
  // frame and one time sync reply.
  std::filesystem::path WriteSample() {
    auto path = dir_ / "sample.trec";
    auto writer = RecordingWriter::Create(path, "unit test");
    EXPECT_TRUE(writer.ok()) << writer.status().ToString();
    for (uint64_t i = 0; i < 10; ++i) {
      for (uint32_t s = 1; s <= 2; ++s) {
        EXPECT_TRUE(
            (*writer)
                ->Append(static_cast<int64_t>(i) * 1'000'000'000, s,
                         BodyFrameMessage(s, i, s == 2 && i == 3 ? 2 : 1))
                .ok());
      }
    }
    wire::Envelope depth;
    depth.mutable_depth_frame()->set_sensor_id(2);
    EXPECT_TRUE((*writer)->Append(9'000'000'000, 2, depth).ok());
    wire::Envelope sync;
    sync.mutable_time_sync_reply()->set_sequence(1);
    EXPECT_TRUE((*writer)->Append(9'000'000'000, 1, sync).ok());
    EXPECT_EQ((*writer)->records_written(), 22u);
    EXPECT_TRUE((*writer)->Close().ok());
    return path;
  }

  std::filesystem::path dir_;
};

TEST_F(RecordingTest, RoundTripsEveryRecord) {
  const auto path = WriteSample();
  ASSERT_TRUE(LooksLikeRecording(path));
  auto contents = ReadRecording(path);
  ASSERT_TRUE(contents.ok()) << contents.status().ToString();
  EXPECT_TRUE(contents->tail_problem.empty()) << contents->tail_problem;
  EXPECT_EQ(contents->header.format_version(), kRecordingFormatVersion);
  EXPECT_EQ(contents->header.description(), "unit test");
  ASSERT_EQ(contents->entries.size(), 22u);
  EXPECT_EQ(contents->entries[3].sensor_id(), 2u);
  EXPECT_EQ(contents->entries[3].t_server_ns(), 1'000'000'000);
  EXPECT_EQ(contents->entries[3].message().body_frame().sequence(), 1u);

  const RecordingSummary s = Summarize(*contents);
  EXPECT_EQ(s.body_frames_by_sensor.at(1), 10u);
  EXPECT_EQ(s.body_frames_by_sensor.at(2), 10u);
  EXPECT_EQ(s.depth_frames_by_sensor.at(2), 1u);
  EXPECT_EQ(s.messages_by_kind.at("body_frame"), 20u);
  EXPECT_EQ(s.messages_by_kind.at("time_sync_reply"), 1u);
  EXPECT_EQ(s.max_bodies_in_frame, 2u);
  EXPECT_DOUBLE_EQ(s.duration_s, 9.0);
  EXPECT_DOUBLE_EQ(s.body_frame_rate_hz, 1.0);
}

TEST(RecordingSummaryTest, TheWorldFrameIsTheLastOneRecorded) {
  RecordingContents contents;
  EXPECT_EQ(Summarize(contents).world_frame, "");

  // The sensors' true poses alone: the simulated room's frame.
  wire::RecordEntry truth;
  truth.mutable_sensor_truth()->set_sensor_id(1);
  contents.entries.push_back(truth);
  EXPECT_EQ(Summarize(contents).world_frame, "simulator");

  // A camera's frame first, the floor marks' after a second calibration:
  // the poses that follow are in the second.
  for (const char* frame : {"reference-sensor", "floor-marks"}) {
    wire::RecordEntry e;
    e.mutable_world_frame()->set_frame(frame);
    e.mutable_world_frame()->set_description(std::string("by ") + frame);
    contents.entries.push_back(e);
  }
  const RecordingSummary s = Summarize(contents);
  EXPECT_EQ(s.world_frame, "floor-marks");
  EXPECT_EQ(s.world_frame_description, "by floor-marks");
}

TEST_F(RecordingTest, CutAnywhereInTheLastRecordKeepsAllEarlierOnes) {
  const auto path = WriteSample();
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Find where the last record starts: read the complete file's records.
  auto full = ReadRecording(path);
  ASSERT_TRUE(full.ok());
  const size_t last_size = 8 + full->entries.back().ByteSizeLong();
  const size_t last_start = bytes.size() - last_size;
  const auto cut_path = dir_ / "cut.trec";
  for (size_t cut = last_start; cut < bytes.size(); ++cut) {
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(cut));
    auto contents = ReadRecording(cut_path);
    ASSERT_TRUE(contents.ok()) << cut;
    EXPECT_EQ(contents->entries.size(), 21u) << "cut at " << cut;
    if (cut == last_start) {
      EXPECT_TRUE(contents->tail_problem.empty()) << cut;
    } else {
      EXPECT_THAT(contents->tail_problem, HasSubstr("cut")) << cut;
      EXPECT_EQ(contents->tail_bytes, cut - last_start);
    }
  }
}

TEST_F(RecordingTest, CorruptRecordStopsReadingAndSaysWhere) {
  const auto path = WriteSample();
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(200);
  f.put('\x5a');
  f.close();
  auto contents = ReadRecording(path);
  ASSERT_TRUE(contents.ok());
  EXPECT_LT(contents->entries.size(), 22u);
  EXPECT_THAT(contents->tail_problem, HasSubstr("checksum"));
}

TEST_F(RecordingTest, RefusesToOverwriteAndRejectsOtherFiles) {
  const auto path = WriteSample();
  auto again = RecordingWriter::Create(path, "x");
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code(), StatusCode::kAlreadyExists);
  EXPECT_THAT(again.status().message(), HasSubstr(path.string()));

  const auto other = dir_ / "walk.bvh";
  std::ofstream(other) << "HIERARCHY\n";
  EXPECT_FALSE(LooksLikeRecording(other));
  auto read = ReadRecording(other);
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.status().message(), HasSubstr("not a trimo recording"));

  auto missing = ReadRecording(dir_ / "nope.trec");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  auto unwritable = RecordingWriter::Create("/nonexistent-dir/x.trec", "x");
  ASSERT_FALSE(unwritable.ok());
  EXPECT_THAT(unwritable.status().message(),
              HasSubstr("/nonexistent-dir/x.trec"));
}

}  // namespace
}  // namespace trimo
