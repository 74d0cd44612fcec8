#include "trimo/formats/c3d.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "trimo/sim/body_model.h"
#include "trimo/sim/scenario.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

// Three frames at 30 Hz: joint j at (0.01 j, 1 + 0.001 f, 2) m in frame f;
// the head missing in frame 1; sigma 40 mm seen by 3 views.
UniformTrack SmallTrack() {
  UniformTrack t;
  t.rate_hz = 30;
  for (int f = 0; f < 3; ++f) {
    JointArray<std::optional<Eigen::Vector3d>> joints;
    JointArray<double> sigma{};
    JointArray<int> views{};
    for (size_t j = 0; j < kJointCount; ++j) {
      joints[j] = Eigen::Vector3d(0.01 * j, 1 + 0.001 * f, 2);
      sigma[j] = 0.04;
      views[j] = 3;
    }
    if (f == 1) joints[Index(JointType::kHead)].reset();
    t.frames.push_back(joints);
    t.sigma_m.push_back(sigma);
    t.views.push_back(views);
  }
  return t;
}

TEST(C3d, WrittenTrackReadsBack) {
  const std::string bytes = FormatC3d(SmallTrack());
  EXPECT_EQ(bytes.size() % 512, 0u);
  auto c = ParseC3d(bytes, "t.c3d");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->float_format);
  EXPECT_EQ(c->rate_hz, 30);
  EXPECT_EQ(c->units, "mm");
  ASSERT_EQ(c->labels.size(), 25u);
  EXPECT_EQ(c->labels[0], "SpineBase");
  EXPECT_EQ(c->labels[24], "ThumbRight");
  ASSERT_EQ(c->frames.size(), 3u);
  EXPECT_FALSE(c->frames[1][Index(JointType::kHead)].has_value());
  ASSERT_TRUE(c->frames[2][7].has_value());
  EXPECT_NEAR((*c->frames[2][7] - Eigen::Vector3d(70, 1002, 2000)).norm(), 0,
              1e-3);
  EXPECT_EQ(c->residuals[0][0], 40);  // whole mm, |scale| 1
}

// A file in the integer format, built byte by byte from the format's
// description: 2 points, 2 frames, scale 0.5 mm, 60 Hz, parameters in
// block 2, data from block 3; point 2 invalid in frame 2.
std::string HandMadeIntegerC3d(uint8_t processor) {
  std::string b(size_t{3} * 512, '\0');
  auto i16 = [&](size_t at, int v) {
    b[at] = static_cast<char>(v & 0xFF);
    b[at + 1] = static_cast<char>((v >> 8) & 0xFF);
  };
  auto f32 = [&](size_t at, float v) { std::memcpy(&b[at], &v, 4); };
  b[0] = 2;
  b[1] = 0x50;
  i16(2, 2);  // points
  i16(6, 1);  // first frame
  i16(8, 2);  // last frame
  f32(12, 0.5f);
  i16(16, 3);  // data start block
  f32(20, 60.0f);
  size_t p = 512;
  b[p + 1] = 0x50;
  b[p + 2] = 1;
  b[p + 3] = static_cast<char>(processor);
  p += 4;
  // Group POINT, id 1: name length, -id, name, offset to next, description.
  b[p] = 5;
  b[p + 1] = -1;
  std::memcpy(&b[p + 2], "POINT", 5);
  i16(p + 7, 3);  // next item 3 bytes after this word
  b[p + 9] = 0;   // no description
  p += 10;
  // POINT:LABELS, char [4, 2].
  b[p] = 6;
  b[p + 1] = 1;
  std::memcpy(&b[p + 2], "LABELS", 6);
  const size_t offset_at = p + 8;
  b[p + 10] = -1;
  b[p + 11] = 2;
  b[p + 12] = 4;
  b[p + 13] = 2;
  std::memcpy(&b[p + 14], "LHEERHEE", 8);
  b[p + 22] = 0;
  i16(offset_at, 0);  // the last item
  // Data: x, y, z, residual word per point, int16, times 0.5 mm.
  size_t d = size_t{2} * 512;
  const int values[2][2][4] = {{{10, 20, 30, 4}, {-2, 0, 8, 1}},
                               {{12, 22, 32, 4}, {0, 0, 0, -1}}};
  for (auto& frame : values)
    for (auto& point : frame)
      for (int v : point) {
        i16(d, v);
        d += 2;
      }
  return b;
}

TEST(C3d, ReadsTheIntegerFormatAsDescribed) {
  auto c = ParseC3d(HandMadeIntegerC3d(84), "int.c3d");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->float_format);
  EXPECT_EQ(c->rate_hz, 60);
  EXPECT_THAT(c->labels, ::testing::ElementsAre("LHEE", "RHEE"));
  ASSERT_EQ(c->frames.size(), 2u);
  EXPECT_EQ(*c->frames[0][0], Eigen::Vector3d(5, 10, 15));
  EXPECT_EQ(*c->frames[0][1], Eigen::Vector3d(-1, 0, 4));
  EXPECT_EQ(c->residuals[0][0], 2.0);  // 4 x 0.5
  EXPECT_FALSE(c->frames[1][1].has_value());
}

TEST(C3d, BadFilesSayWhatIsWrong) {
  auto dec = ParseC3d(HandMadeIntegerC3d(85), "dec.c3d");
  ASSERT_FALSE(dec.ok());
  EXPECT_THAT(dec.status().message(), HasSubstr("dec.c3d: DEC byte order"));
  std::string cut = FormatC3d(SmallTrack());
  cut.resize(cut.size() - 512);
  auto short_file = ParseC3d(cut, "cut.c3d");
  ASSERT_FALSE(short_file.ok());
  EXPECT_THAT(short_file.status().message(), HasSubstr("ends after"));
  auto text = ParseC3d(std::string(600, 'x'), "notes.c3d");
  ASSERT_FALSE(text.ok());
  EXPECT_THAT(text.status().message(), HasSubstr("not a C3D file"));
  // Every truncation of a valid file is an error or a shorter read, never
  // a crash.
  const std::string whole = FormatC3d(SmallTrack());
  for (size_t n = 0; n < whole.size(); n += 37) {
    (void)ParseC3d(whole.substr(0, n), "part.c3d");
  }
}

// A lab's file of joint centres as a motion: z up, centimetres, labels
// with the subject's prefix, the head missing in frame 1. Frame f is the
// standing pose moved 10 cm along +x per frame (in trimo's axes), so the
// expected joints come from the pose and the axis change alone:
// trimo (x, y, z) is the file's (x, -z, y).
C3dPoints LabFile() {
  const JointPositions pose = StandingPose();
  C3dPoints c;
  c.rate_hz = 100;
  c.units = "cm";
  c.x_screen = "+X";
  c.y_screen = "+Z";
  for (JointType j : AllJoints())
    c.labels.push_back("Anna:" + std::string(JointName(j)));
  for (int f = 0; f < 3; ++f) {
    std::vector<std::optional<Eigen::Vector3d>> row;
    for (JointType j : AllJoints()) {
      const Eigen::Vector3d p = pose[Index(j)] + Eigen::Vector3d(0.1 * f, 0, 0);
      row.emplace_back(Eigen::Vector3d(p.x(), -p.z(), p.y()) * 100);
    }
    if (f == 1) row[Index(JointType::kHead)].reset();
    c.frames.push_back(row);
  }
  return c;
}

TEST(C3d, JointCentresFromALabAreAMotion) {
  auto m = C3dToMotion(LabFile(), "lab.c3d");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->frame_rate_hz, 100);
  ASSERT_EQ(m->frames.size(), 3u);
  const JointPositions pose = StandingPose();
  for (int f = 0; f < 3; ++f) {
    for (JointType j : AllJoints()) {
      const Eigen::Vector3d want =
          pose[Index(j)] + Eigen::Vector3d(0.1 * f, 0, 0);
      EXPECT_LT((m->frames[static_cast<size_t>(f)][Index(j)] - want).norm(),
                1e-9)
          << "frame " << f << " " << JointName(j);
    }
  }
}

TEST(C3d, TrimosOwnExportPlaysAsAMotion) {
  // A standing person 2 s long, written by the exporter, read back by the
  // simulator's motion loader.
  UniformTrack t;
  t.rate_hz = 30;
  const JointPositions pose = StandingPose();
  for (int f = 0; f < 60; ++f) {
    JointArray<std::optional<Eigen::Vector3d>> joints;
    for (size_t j = 0; j < kJointCount; ++j) joints[j] = pose[j];
    t.frames.push_back(joints);
    t.sigma_m.push_back({});
    t.views.push_back({});
  }
  const auto path = std::filesystem::temp_directory_path() /
                    ("trimo_c3d_motion_" + std::to_string(::getpid()) + ".c3d");
  ASSERT_TRUE(WriteC3d(t, path).ok());
  auto clip = ReadC3dMotion(path);
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  EXPECT_EQ(clip->frames.size(), 60u);
  EXPECT_NEAR(HeadToFootHeight(clip->frames[0]), HeadToFootHeight(pose), 1e-6);
  auto motion = LoadMotion(path.string());
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  EXPECT_NEAR((*motion)->PeriodSeconds(), 2 * 59.0 / 30, 0.05);
  std::filesystem::remove(path);
}

TEST(C3d, FilesThatAreNotAMotionSayWhy) {
  C3dPoints inches = LabFile();
  inches.units = "in";
  auto a = C3dToMotion(inches, "in.c3d");
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("POINT:UNITS is 'in'"));

  auto markers = ParseC3d(HandMadeIntegerC3d(84), "markers.c3d");
  ASSERT_TRUE(markers.ok());
  auto b = C3dToMotion(*markers, "markers.c3d");
  ASSERT_FALSE(b.ok());
  EXPECT_THAT(b.status().message(), HasSubstr("LHEE, RHEE"));
  EXPECT_THAT(b.status().message(), HasSubstr("not joint centres"));

  C3dPoints no_knee = LabFile();
  for (auto& row : no_knee.frames) row[Index(JointType::kKneeLeft)].reset();
  auto c = C3dToMotion(no_knee, "knee.c3d");
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.status().message(),
              HasSubstr("Anna:KneeLeft (for the Kinect joint KneeLeft) has no "
                        "valid sample"));

  C3dPoints sideways = LabFile();
  sideways.y_screen = "+Y";  // the file is z up: a person lying down
  auto d = C3dToMotion(sideways, "lying.c3d");
  ASSERT_FALSE(d.ok());
  EXPECT_THAT(d.status().message(), HasSubstr("not a person standing"));
}

}  // namespace
}  // namespace trimo
