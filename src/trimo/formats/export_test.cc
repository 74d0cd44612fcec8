#include "trimo/formats/export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "trimo/formats/bvh.h"
#include "trimo/formats/test_data.h"
#include "trimo/formats/trc.h"
#include "trimo/sim/scenario.h"

namespace trimo {
namespace {

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / "trimo_export_test";
    std::filesystem::create_directories(dir_);
    // Ground truth of a simulated walk, 3 s at 30 Hz, as fused frames.
    Scenario scenario;
    scenario.people = {PersonScenario{"walk_arm_swing"}};
    scene_ = *BuildScene(scenario);
    for (int i = 0; i < 90; ++i) {
      ExportFrame f;
      f.t_s = 10 + i / 30.0;
      ExportPerson p;
      p.id = 4;
      const JointPositions pose = scene_.PoseInWorld(0, f.t_s);
      for (int j = 0; j < kJointCount; ++j) {
        p.joints[j] = {true, pose[j], 3, 0.01};
      }
      // One joint missing in one frame.
      if (i == 5) p.joints[6].valid = false;
      f.people.push_back(p);
      frames_.push_back(f);
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
  Scene scene_;
  std::vector<ExportFrame> frames_;
};

TEST_F(ExportTest, TrcReadsBackAsOpenSimsOwnFileDoes) {
  auto track = ResampleTrack(frames_, 30);
  ASSERT_TRUE(track.ok()) << track.status().message();
  EXPECT_EQ(track->person_id, 4u);
  ASSERT_EQ(track->frames.size(), 90u);
  const auto path = dir_ / "walk.trc";
  ASSERT_TRUE(WriteTrc(*track, path).ok());
  auto ours = ReadTrc(path);
  ASSERT_TRUE(ours.ok()) << ours.status().message();
  auto opensim = ReadTrc(testing::DataPath("opensim/subject01_walk1.trc"));
  ASSERT_TRUE(opensim.ok()) << opensim.status().message();
  // The same reader takes both: rates, units, names, rows.
  EXPECT_EQ(ours->units, opensim->units);
  EXPECT_DOUBLE_EQ(ours->data_rate_hz, 30);
  ASSERT_EQ(ours->markers.size(), 25u);
  EXPECT_EQ(ours->markers[0], "SpineBase");
  EXPECT_EQ(ours->markers[24], "ThumbRight");
  ASSERT_EQ(ours->frame_count(), 90u);
  EXPECT_NEAR(ours->times_s[89], 89 / 30.0, 1e-6);
  for (size_t i = 0; i < 90; ++i) {
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d& got = ours->positions_m[i][j];
      if (i == 5 && j == 6) {
        EXPECT_TRUE(std::isnan(got.x()));
        continue;
      }
      EXPECT_LT((got - frames_[i].people[0].joints[j].position).norm(), 1e-6);
    }
  }
  // Header lines laid out as OpenSim's (line 3 holds the numbers).
  std::ifstream a(path), b(testing::DataPath("opensim/subject01_walk1.trc"));
  for (int line = 1; line <= 5; ++line) {
    std::string la, lb;
    std::getline(a, la);
    std::getline(b, lb);
    if (line == 3) continue;
    const size_t fields = line == 2 ? 8 : 2;
    auto head = [&](const std::string& s) {
      size_t pos = 0;
      for (size_t k = 0; k < fields && pos != std::string::npos; ++k)
        pos = s.find('\t', pos + (k ? 1 : 0));
      return s.substr(0, pos);
    };
    EXPECT_EQ(head(la), head(lb)) << "line " << line;
  }
}

TEST_F(ExportTest, CsvAndJsonCarryEveryJointWithItsQuality) {
  ASSERT_TRUE(WriteCsv(frames_, dir_ / "walk.csv").ok());
  std::ifstream csv(dir_ / "walk.csv");
  std::string line;
  int rows = 0, invalid = 0;
  std::getline(csv, line);
  EXPECT_EQ(line, "t_s,person,joint,x_m,y_m,z_m,valid,views,sigma_m");
  while (std::getline(csv, line)) {
    ++rows;
    if (line.find(",,,") != std::string::npos) ++invalid;
  }
  EXPECT_EQ(rows, 90 * 25);
  EXPECT_EQ(invalid, 1);
  ASSERT_TRUE(WriteJson(frames_, dir_ / "walk.json").ok());
  std::ifstream js(dir_ / "walk.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  ASSERT_EQ(j["frames"].size(), 90u);
  EXPECT_TRUE(j["frames"][5]["people"][0]["joints"][6].is_null());
  EXPECT_NEAR(
      j["frames"][0]["people"][0]["joints"][3]["position"][1].get<double>(),
      frames_[0].people[0].joints[3].position.y(), 1e-9);
  EXPECT_EQ(j["frames"][0]["people"][0]["joints"][3]["views"], 3);
}

TEST_F(ExportTest, BvhReproducesTheBonesItWasMadeFrom) {
  auto track = ResampleTrack(frames_, 30);
  ASSERT_TRUE(track.ok());
  const auto path = dir_ / "walk.bvh";
  ASSERT_TRUE(WriteBvh(*track, path).ok());
  auto bvh = ReadBvh(path);
  ASSERT_TRUE(bvh.ok()) << bvh.status().message();
  ASSERT_EQ(bvh->frame_count(), 90u);
  const std::vector<std::string> names = bvh->PointNames();
  auto index = [&](JointType j) {
    return static_cast<size_t>(
        std::find(names.begin(), names.end(), JointName(j)) - names.begin());
  };
  for (size_t f : {0u, 40u, 89u}) {
    const auto points = bvh->PointPositions(f);
    const auto& truth = frames_[f].people[0].joints;
    EXPECT_LT((points[index(JointType::kSpineBase)] - truth[0].position).norm(),
              1e-4);
    // The limb chains the rotations are solved for: same directions.
    const std::pair<JointType, JointType> bones[] = {
        {JointType::kShoulderLeft, JointType::kElbowLeft},
        {JointType::kElbowLeft, JointType::kWristLeft},
        {JointType::kHipRight, JointType::kKneeRight},
        {JointType::kKneeRight, JointType::kAnkleRight},
        {JointType::kNeck, JointType::kHead}};
    for (const auto& [a, b] : bones) {
      const Eigen::Vector3d got =
          (points[index(b)] - points[index(a)]).normalized();
      const Eigen::Vector3d want =
          (truth[b].position - truth[a].position).normalized();
      EXPECT_LT(std::acos(std::clamp(got.dot(want), -1.0, 1.0)) * 180 / M_PI,
                1.0)
          << JointName(a) << "-" << JointName(b) << " frame " << f;
    }
  }
}

TEST(ExportErrorsTest, ARecordingWithoutFusedFramesSaysWhatToDo) {
  RecordingContents empty;
  auto f = FusedFramesOf(empty);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("trimo fuse"), std::string::npos);
}

// One frame stamped far in the future (a client's clock gone wrong) makes
// no grid of millions of frames: a clear error with the gap, at once.
TEST_F(ExportTest, AFrameFarFromTheOthersIsNamedNotResampled) {
  frames_.back().t_s += 1e6;
  auto track = ResampleTrack(frames_, 30);
  ASSERT_FALSE(track.ok());
  EXPECT_EQ(track.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(track.status().message().find("widest gap is 1000000.0 s"),
            std::string::npos)
      << track.status().message();
  // A long session is not refused: 2 h of frames.
  frames_.back().t_s = 10 + 7200;
  EXPECT_TRUE(ResampleTrack(frames_, 30).ok());
}

// The motion file: the coordinates' display values under OpenSim's names.
TEST_F(ExportTest, MotFileHoldsTheTrackInDegrees) {
  CoordinateTrack track;
  for (int i = 0; i < 3; ++i) {
    Coordinates q{};
    q[Index(Coordinate::kKneeAngleR)] = 0.5 * i;  // rad
    q[Index(Coordinate::kPelvisTy)] = 0.9;        // m
    track.t_s.push_back(i / 30.0);
    track.q.push_back(q);
  }
  const auto path = dir_ / "a.mot";
  ASSERT_TRUE(WriteMot(track, path).ok());
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_EQ(lines[2], "nRows=3");
  EXPECT_EQ(lines[3], "nColumns=30");
  EXPECT_EQ(lines[4], "inDegrees=yes");
  const auto end = std::find(lines.begin(), lines.end(), "endheader");
  ASSERT_NE(end, lines.end());
  // Labels, then rows: the knee at 0.5 rad in the second row is 28.6479 deg.
  const std::string& labels = *(end + 1);
  EXPECT_EQ(labels.rfind("time\tpelvis_tilt\tpelvis_list", 0), 0u);
  std::istringstream row(*(end + 3));
  std::vector<double> values;
  for (double v; row >> v;) values.push_back(v);
  ASSERT_EQ(values.size(), 30u);
  EXPECT_NEAR(values[1 + Index(Coordinate::kKneeAngleR)], 28.647890, 1e-5);
  EXPECT_NEAR(values[1 + Index(Coordinate::kPelvisTy)], 0.9, 1e-9);
}

}  // namespace
}  // namespace trimo
