#include "trimo/calib/calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "trimo/calib/calibration_file.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"

namespace trimo {
namespace {

constexpr double kNoiseM = 0.002;  // per-axis detection noise

// Wand samples as each sensor of `rig` would report them: the scene's tip
// in its camera space with Gaussian noise, at 30 Hz with a per-sensor
// phase, when it is in front of the sensor.
std::vector<PointSample> WandSamples(const Rig& rig, const WandSpec& wand,
                                     double seconds, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, kNoiseM);
  std::vector<PointSample> out;
  for (const VirtualSensor& s : rig.sensors) {
    const double phase = 0.011 * s.id;
    for (double t = phase; t < seconds; t += 1.0 / 30) {
      const Eigen::Vector3d p =
          s.world_from_sensor.Inverse() * wand.TipAt(t) +
          Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      const auto px = s.camera.Project(p);
      if (!px || !s.camera.InImage(*px) || p.z() < 0.5) continue;
      out.push_back({s.id, t, 0, p, 1});
    }
  }
  return out;
}

std::map<uint32_t, PinholeCamera> Cameras(const Rig& rig) {
  std::map<uint32_t, PinholeCamera> m;
  for (const VirtualSensor& s : rig.sensors) m[s.id] = s.camera;
  return m;
}

WandSpec WavedWandWithMarks() {
  WandSpec w;
  w.waved = true;
  w.tip_centre = {0, 1.1, 0};
  w.AddFloorMarks(0.5);
  return w;
}

// Every sensor of `rig` within the calibration's targets of its true pose:
// 5 mm and 0.3 degrees.
void ExpectEveryPoseWithinTargets(const Rig& rig, const Calibration& c) {
  for (const VirtualSensor& s : rig.sensors) {
    const SensorCalibration* sc = c.Find(s.id);
    ASSERT_NE(sc, nullptr) << s.id;
    EXPECT_LT((sc->world_from_sensor.translation - s.position()).norm(), 0.005)
        << s.id;
    EXPECT_LT(RotationAngleBetween(sc->world_from_sensor, s.world_from_sensor) *
                  180 / M_PI,
              0.3)
        << s.id;
  }
}

TEST(CalibrationTest, MovingWandRecoversEveryPoseInTheWorldFrame) {
  for (const char* name : {"thesis4", "ring8"}) {
    SCOPED_TRACE(name);
    const Rig rig = *MakeRigPreset(name);
    const auto samples = WandSamples(rig, WavedWandWithMarks(), 25, 11);
    auto c = CalibrateWithWand(samples, Cameras(rig));
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->world_frame, WorldFrame::kFloorMarks);
    for (const VirtualSensor& s : rig.sensors) {
      const SensorCalibration* sc = c->Find(s.id);
      ASSERT_NE(sc, nullptr);
      // With 2 mm noise on hundreds of shared points the poses are good to
      // about a millimetre; the floor marks (about 45 samples each) fix the
      // world frame to about the same.
      EXPECT_LT((sc->world_from_sensor.translation - s.position()).norm(),
                0.005);
      EXPECT_LT(
          RotationAngleBetween(sc->world_from_sensor, s.world_from_sensor) *
              180 / M_PI,
          0.3);
      // Residual of isotropic noise: sqrt(3) sigma, less what the fit takes.
      EXPECT_NEAR(sc->residual_rms_m, std::sqrt(3.0) * kNoiseM, 0.0015);
    }
  }
}

// `victim` takes a hand, swinging 1-2 m from the wand, for the wand at the
// samples' times `when` says. How many of its samples there are, and how
// many were replaced.
template <typename When>
std::pair<int, int> TakeAHandForTheWand(const VirtualSensor& victim,
                                        std::vector<PointSample>* samples,
                                        When&& when) {
  const Rigid3 sensor_from_world = victim.world_from_sensor.Inverse();
  int replaced = 0, total = 0;
  for (PointSample& p : *samples) {
    if (p.sensor_id != victim.id) continue;
    ++total;
    if (!when(p.t_s)) continue;
    const Eigen::Vector3d hand(0.8 * std::sin(2.1 * p.t_s), 1.0,
                               1.2 + 0.3 * std::cos(1.3 * p.t_s));
    p.in_sensor = sensor_from_world * hand;
    ++replaced;
  }
  return {total, replaced};
}

// A person in the room: one sensor takes a hand for the wand in a third
// of its frames (runs of a second at a
// time, as while the wand is hidden behind the person).
TEST(CalibrationTest, WrongDetectionsInRunsDoNotMoveThePoses) {
  for (const char* name : {"thesis4", "ring8"}) {
    SCOPED_TRACE(name);
    const Rig rig = *MakeRigPreset(name);
    auto samples = WandSamples(rig, WavedWandWithMarks(), 25, 11);
    const VirtualSensor& victim = rig.sensors[1];
    // The marks stay clean (the floor frame is tested elsewhere).
    const auto [total, replaced] = TakeAHandForTheWand(
        victim, &samples,
        [](double t) { return t >= 5.0 && std::fmod(t, 3.0) <= 1.0; });
    ASSERT_GT(replaced, total / 4);
    auto c = CalibrateWithWand(samples, Cameras(rig));
    ASSERT_TRUE(c.ok()) << c.status().message();
    // As good as without them (the test above): the wrong ones are
    // outliers, left out, not averaged in.
    ExpectEveryPoseWithinTargets(rig, *c);
    EXPECT_GT(c->Find(victim.id)->outliers, replaced / 2);
  }
}

// The same hand taken for the wand in most of the sensor's frames: what
// agrees with the others is a minority, and the pose it gives may be a
// coincidence of the hand's path with the tip's. Refused, naming the
// sensor, rather than placed.
TEST(CalibrationTest, ASensorThatMostlySawSomethingElseIsNamed) {
  const Rig rig = *MakeRigPreset("thesis4");
  auto samples = WandSamples(rig, WavedWandWithMarks(), 25, 11);
  const VirtualSensor& victim = rig.sensors[1];
  const auto [total, replaced] =
      TakeAHandForTheWand(victim, &samples, [](double t) { return t >= 10.0; });
  ASSERT_GT(2 * replaced, total);
  for (bool closed_form : {false, true}) {
    const Status s = closed_form
                         ? CheckWandPlacement(samples, Cameras(rig))
                         : CalibrateWithWand(samples, Cameras(rig)).status();
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.message();
    const std::string& message = s.message();
    EXPECT_NE(message.find("sensor " + std::to_string(victim.id) + " shares"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("taken something else"), std::string::npos)
        << message;
  }
}

// Floor marks partly hidden (a person beside the mark, the wand's shaft
// and the hand over the tip): while the tip rests on each mark, only one
// sensor sees it, a different one for each mark, and that one in two
// frames of three. The world frame still comes from the marks.
TEST(CalibrationTest, MarksSeenByOneSensorEachStillGiveTheWorldFrame) {
  for (const char* name : {"thesis4", "ring8"}) {
    SCOPED_TRACE(name);
    const Rig rig = *MakeRigPreset(name);
    const WandSpec wand = WavedWandWithMarks();
    const std::vector<PointSample> all = WandSamples(rig, wand, 25, 12);
    // From when the tip sets off toward a mark to when it has left it.
    auto mark_at = [&](double t) {
      for (size_t m = 0; m < wand.rests.size(); ++m) {
        if (t > wand.rests[m].start_s - 0.5 && t < wand.rests[m].end_s + 0.25)
          return static_cast<int>(m);
      }
      return -1;
    };
    // Each mark's one sensor: of those not yet chosen, the one that sees it
    // most.
    std::vector<uint32_t> seer;
    for (size_t m = 0; m < wand.rests.size(); ++m) {
      std::map<uint32_t, int> seen;
      for (const PointSample& p : all)
        if (mark_at(p.t_s) == static_cast<int>(m)) ++seen[p.sensor_id];
      for (uint32_t id : seer) seen.erase(id);
      ASSERT_FALSE(seen.empty());
      seer.push_back(std::max_element(seen.begin(), seen.end(),
                                      [](const auto& a, const auto& b) {
                                        return a.second < b.second;
                                      })
                         ->first);
    }
    std::vector<PointSample> samples;
    int kept_on_marks = 0;
    for (const PointSample& p : all) {
      const int mark = mark_at(p.t_s);
      if (mark >= 0) {
        if (p.sensor_id != seer[static_cast<size_t>(mark)]) continue;
        if (std::lround(p.t_s * 30) % 3 == 0) continue;
        ++kept_on_marks;
      }
      samples.push_back(p);
    }
    ASSERT_GT(kept_on_marks, 3 * 25);
    auto c = CalibrateWithWand(samples, Cameras(rig));
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->world_frame, WorldFrame::kFloorMarks)
        << c->world_frame_description;
    // One sensor's 2 mm noise over about 30 samples a mark: the marks to
    // half a millimetre, the axes to about 0.05 degrees, which moves a
    // sensor 4 m out by 3-4 mm at most.
    ExpectEveryPoseWithinTargets(rig, *c);
  }
}

TEST(CalibrationTest, MarksSeenInFewFramesStillGiveTheWorldFrame) {
  // A loaded client renders a few depth frames a second: while the tip
  // rests on the marks (the first 5 s) each sensor gives one position in
  // 8, 3.75 a second, further apart than moving positions are
  // interpolated.
  const Rig rig = *MakeRigPreset("thesis4");
  const auto samples = WandSamples(rig, WavedWandWithMarks(), 20, 4);
  std::vector<PointSample> sparse;
  int n = 0;
  for (const PointSample& p : samples)
    if (p.t_s >= 5 || n++ % 8 == 0) sparse.push_back(p);
  auto c = CalibrateWithWand(sparse, Cameras(rig));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->world_frame, WorldFrame::kFloorMarks)
      << c->world_frame_description;
  ExpectEveryPoseWithinTargets(rig, *c);
  // Interpolating a still tip only as far as a moving one, the rests
  // break up and the marks are lost.
  CalibrationOptions moving_only;
  moving_only.max_still_gap_s = moving_only.max_gap_s;
  auto lost = CalibrateWithWand(sparse, Cameras(rig), moving_only);
  ASSERT_TRUE(lost.ok()) << lost.status().message();
  EXPECT_EQ(lost->world_frame, WorldFrame::kReferenceSensor);
}

TEST(CalibrationTest, BriefWrongDetectionsDoNotSplitAFloorMark) {
  // A hurried user holds each mark 0.7 s, a walker hides it from two of
  // the four sensors, and each of the other two takes something else (the
  // walker's head, 2 m off) for the tip in two frames of the hold: what
  // `trimo eval floor-marks` met. The sensors search 15 depth frames a
  // second. Interpolated with the true tip, those frames make the two
  // views disagree and cut the hold shorter than the rest rule's 0.5 s.
  const Rig rig = *MakeRigPreset("thesis4");
  WandSpec wand;
  wand.waved = true;
  wand.tip_centre = {0, 1.1, 0};
  wand.AddFloorMarks(0.5, 0.7);
  std::vector<PointSample> samples;
  int k = 0;
  for (const PointSample& p : WandSamples(rig, wand, 20, 6)) {
    if (k++ % 2 != 0) continue;  // 15 Hz
    bool hidden = false;
    for (size_t m = 0; m < wand.rests.size(); ++m) {
      const WandRest& r = wand.rests[m];
      // Mark m hidden from sensors m + 1 and m + 2 (of 1-4).
      hidden = hidden || (p.t_s >= r.start_s - 0.3 && p.t_s < r.end_s + 0.3 &&
                          (p.sensor_id == m + 1 || p.sensor_id == m + 2));
    }
    if (!hidden) samples.push_back(p);
  }
  // Of the two sensors that see a mark, the first errs early in the hold,
  // the second late (two frames each): what is left between is shorter
  // than the rest rule.
  int replaced = 0;
  for (size_t m = 0; m < wand.rests.size(); ++m) {
    const WandRest& r = wand.rests[m];
    int which = 0;
    for (const VirtualSensor& s : rig.sensors) {
      if (s.id == m + 1 || s.id == m + 2) continue;  // hidden
      const double start = which++ == 0 ? r.start_s + 0.05 : r.end_s - 0.2;
      int n = 0;
      for (PointSample& p : samples) {
        if (p.sensor_id != s.id || p.t_s < start || n >= 2) continue;
        p.in_sensor = s.world_from_sensor.Inverse() *
                      (r.tip + Eigen::Vector3d(0.3, 1.6, 0.8));
        ++n;
        ++replaced;
      }
    }
  }
  ASSERT_EQ(replaced, 12);
  auto c = CalibrateWithWand(samples, Cameras(rig));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->world_frame, WorldFrame::kFloorMarks)
      << c->world_frame_description;
  ExpectEveryPoseWithinTargets(rig, *c);
  // Kept in, the jumps split the holds and the marks are lost.
  CalibrationOptions kept;
  kept.max_jump_window_s = 0;
  auto lost = CalibrateWithWand(samples, Cameras(rig), kept);
  ASSERT_TRUE(lost.ok()) << lost.status().message();
  EXPECT_NE(lost->world_frame, WorldFrame::kFloorMarks);
}

TEST(CalibrationTest, TheFloorMarkCheckNamesTheMarksStillMissing) {
  // A user who has set the tip on the origin only, on the origin and +x,
  // on all three, and on none: the check asks for the ones still missing
  // (by the order asked), or is satisfied.
  const Rig rig = *MakeRigPreset("thesis4");
  const Eigen::Vector3d up(0, 0.04, 0);
  const std::vector<Eigen::Vector3d> marks = {up, Eigen::Vector3d(1, 0, 0) + up,
                                              Eigen::Vector3d(0, 0, 1) + up};
  const std::vector<std::string> expected = {
      "none of the 3 still periods", "on the +x mark", "on the +z mark", ""};
  for (size_t set = 0; set <= marks.size(); ++set) {
    SCOPED_TRACE(set);
    WandSpec wand;
    wand.waved = true;
    wand.tip_centre = {0, 1.1, 0};
    if (set > 0)
      wand.AddMarks(0.5, 1.5,
                    std::vector<Eigen::Vector3d>(
                        marks.begin(), marks.begin() + static_cast<long>(set)));
    const Status s =
        CheckFloorMarks(WandSamples(rig, wand, 20, 8), Cameras(rig));
    if (expected[set].empty()) {
      EXPECT_TRUE(s.ok()) << s.message();
    } else {
      EXPECT_EQ(s.code(), StatusCode::kNotFound) << s.message();
      EXPECT_NE(s.message().find(expected[set]), std::string::npos)
          << s.message();
    }
  }
}

TEST(CalibrationTest, TwoPositionIsExactForUprightSensorsOnly) {
  // Held still at 1 m height (every sensor sees it there), at the origin
  // and 1 m along +x.
  WandSpec w;
  w.tip_centre = {0, 1.0, 0};
  w.AddMarks(0.5, 1.5, {{0, 1.0, 0}, {1, 1.0, 0}});
  CalibrationOptions o;
  o.first_mark_in_world = {0, 1.0, 0};
  // Upright sensors (thesis4 looks level at its own height): exact up to
  // noise.
  const Rig upright = *MakeRigPreset("thesis4");
  auto c =
      CalibrateTwoPosition(WandSamples(upright, w, 4, 3), Cameras(upright), o);
  ASSERT_TRUE(c.ok()) << c.status().message();
  for (const VirtualSensor& s : upright.sensors) {
    const SensorCalibration* sc = c->Find(s.id);
    EXPECT_LT((sc->world_from_sensor.translation - s.position()).norm(), 0.01);
    EXPECT_LT(RotationAngleBetween(sc->world_from_sensor, s.world_from_sensor) *
                  180 / M_PI,
              1.0);
  }
  // Pitched sensors break its assumption: ring8's are pitched 13-21 deg.
  const Rig pitched = *MakeRigPreset("ring8");
  auto p =
      CalibrateTwoPosition(WandSamples(pitched, w, 4, 3), Cameras(pitched), o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  double worst = 0;
  for (const VirtualSensor& s : pitched.sensors) {
    worst =
        std::max(worst, RotationAngleBetween(p->Find(s.id)->world_from_sensor,
                                             s.world_from_sensor));
  }
  EXPECT_GT(worst * 180 / M_PI, 10);
}

TEST(CalibrationTest, ASensorThatNeverSawTheWandIsNamed) {
  const Rig rig = *MakeRigPreset("thesis4");
  auto samples = WandSamples(rig, WavedWandWithMarks(), 10, 1);
  std::erase_if(samples, [](const PointSample& s) { return s.sensor_id == 3; });
  auto c = CalibrateWithWand(samples, Cameras(rig));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("sensor 3 never saw the wand"),
            std::string::npos)
      << c.status().message();
}

TEST(CalibrationTest, TooFewSharedObservationsAreAnError) {
  const Rig rig = *MakeRigPreset("thesis4");
  const auto samples = WandSamples(rig, WavedWandWithMarks(), 0.6, 1);
  auto c = CalibrateWithWand(samples, Cameras(rig));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("shares only"), std::string::npos)
      << c.status().message();
}

TEST(CalibrationTest, PlacementCheckSaysWhatTheSolveWouldSay) {
  const Rig rig = *MakeRigPreset("thesis4");
  const auto cameras = Cameras(rig);
  const auto short_wave = WandSamples(rig, WavedWandWithMarks(), 0.6, 1);
  const Status too_short = CheckWandPlacement(short_wave, cameras);
  EXPECT_EQ(too_short.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(too_short.message(),
            CalibrateWithWand(short_wave, cameras).status().message());

  // A sensor whose first 4 s are stamped 0.15-0.3 s off (a client
  // stalling under load): those positions disagree with the other
  // sensors'. No floor marks: a mark's rest would
  // agree whatever its time.
  WandSpec waved;
  waved.waved = true;
  waved.tip_centre = {0, 1.1, 0};
  auto samples = WandSamples(rig, waved, 20, 1);
  constexpr double kStampError[] = {0.2, -0.3, -0.15, 0.15, 0.3, -0.2};
  int n = 0;
  for (PointSample& p : samples)
    if (p.sensor_id == 2 && p.t_s < 4) p.t_s += kStampError[n++ % 6];
  std::vector<PointSample> first_part;
  for (const PointSample& p : samples)
    if (p.t_s < 4.5) first_part.push_back(p);
  const Status early = CheckWandPlacement(first_part, cameras);
  EXPECT_EQ(early.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(early.message().find("agree on one pose"), std::string::npos)
      << early.message();
  // Waving on gives enough agreeing positions: the check and the solve
  // both place every sensor.
  EXPECT_TRUE(CheckWandPlacement(samples, cameras).ok());
  auto c = CalibrateWithWand(samples, cameras);
  ASSERT_TRUE(c.ok()) << c.status().message();
  // Without floor marks the world is the reference sensor's: compare
  // each pose relative to it.
  const uint32_t ref = rig.sensors.front().id;
  const Rigid3 truth_ref = rig.sensors.front().world_from_sensor;
  for (const VirtualSensor& v : rig.sensors) {
    const Rigid3 want = truth_ref.Inverse() * v.world_from_sensor;
    const Rigid3 got = c->Find(ref)->world_from_sensor.Inverse() *
                       c->Find(v.id)->world_from_sensor;
    EXPECT_LT((got.translation - want.translation).norm(), 0.005) << v.id;
  }
}

TEST(CalibrationTest, AnOptionOutOfRangeIsNamed) {
  const Rig rig = *MakeRigPreset("thesis4");
  const auto samples = WandSamples(rig, WavedWandWithMarks(), 5, 1);
  CalibrationOptions o;
  o.grid_rate_hz = 0;
  auto c = CalibrateWithWand(samples, Cameras(rig), o);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().message(), "option grid_rate_hz is 0, not in (0, 1000]");
  o = CalibrationOptions();
  o.min_samples = 2;
  EXPECT_EQ(CheckWandPlacement(samples, Cameras(rig), o).message(),
            "option min_samples is 2, not in [3, inf)");
}

TEST(CalibrationTest, WandMovedAlongALineIsDegenerate) {
  const Rig rig = *MakeRigPreset("thesis4");
  WandSpec w;
  w.waved = true;
  w.wave_extent = {0.8, 0, 0};  // only along x
  const auto samples = WandSamples(rig, w, 20, 1);
  auto c = CalibrateWithWand(samples, Cameras(rig));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("lie on a line"), std::string::npos)
      << c.status().message();
}

TEST(CalibrationTest, WithoutFloorMarksTheFrameIsTheReferenceSensors) {
  const Rig rig = *MakeRigPreset("thesis4");
  WandSpec w;
  w.waved = true;
  auto c = CalibrateWithWand(WandSamples(rig, w, 20, 2), Cameras(rig));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->world_frame, WorldFrame::kReferenceSensor);
  EXPECT_NE(c->world_frame_description.find("no floor marks"),
            std::string::npos);
  // Relative poses are still right.
  const VirtualSensor& a = rig.sensors[0];
  const VirtualSensor& b = rig.sensors[1];
  const Rigid3 est = c->Find(a.id)->world_from_sensor.Inverse() *
                     c->Find(b.id)->world_from_sensor;
  const Rigid3 truth = a.world_from_sensor.Inverse() * b.world_from_sensor;
  EXPECT_LT((est.translation - truth.translation).norm(), 0.005);
  // --require-floor-marks refuses it, saying what was found and what to do.
  const Status refused = RequireFloorMarks(*c);
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition);
  const std::string& message = refused.message();
  EXPECT_NE(message.find("floor marks were not found"), std::string::npos)
      << message;
  EXPECT_NE(message.find(c->world_frame_description), std::string::npos)
      << message;
  EXPECT_NE(message.find("1 m along +x"), std::string::npos) << message;
  // With the marks it is satisfied.
  auto marked = CalibrateWithWand(WandSamples(rig, WavedWandWithMarks(), 20, 2),
                                  Cameras(rig));
  ASSERT_TRUE(marked.ok()) << marked.status().message();
  EXPECT_TRUE(RequireFloorMarks(*marked).ok());
}

TEST(CalibrationTest, AWandHeldStillInTheAirIsNoFloorMark) {
  // The user holds the wand still at chest height before setting it on the
  // marks, and again between the second and the third: the first three
  // rests are not the marks, and taking them would tilt the world.
  const Rig rig = *MakeRigPreset("thesis4");
  WandSpec w;
  w.waved = true;
  w.tip_centre = {0, 1.1, 0};
  const Eigen::Vector3d up(0, w.tip_radius_m, 0);
  w.AddMarks(0.5, 1.5,
             {Eigen::Vector3d(0.3, 1.3, 0.2), up, Eigen::Vector3d(1, 0, 0) + up,
              Eigen::Vector3d(0.5, 1.0, 0.6), Eigen::Vector3d(0, 0, 1) + up});
  const auto samples = WandSamples(rig, w, 30, 5);
  auto c = CalibrateWithWand(samples, Cameras(rig));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_NE(
      c->world_frame_description.find("floor marks at 2.5 s, 4.5 s and 8.5 s"),
      std::string::npos)
      << c->world_frame_description;
  for (const VirtualSensor& s : rig.sensors) {
    const SensorCalibration* sc = c->Find(s.id);
    ASSERT_NE(sc, nullptr);
    EXPECT_LT((sc->world_from_sensor.translation - s.position()).norm(), 0.01);
    EXPECT_LT(RotationAngleBetween(sc->world_from_sensor, s.world_from_sensor) *
                  180 / M_PI,
              0.5);
  }
}

TEST(CalibrationTest, FindRestsFindsStillPeriodsOnly) {
  std::vector<std::pair<double, Eigen::Vector3d>> path;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 30.0;
    Eigen::Vector3d p(std::sin(t), 0, 0);
    if (t >= 2 && t < 3.5) p = {5, 0, 0};
    path.emplace_back(t, p);
  }
  const auto rests = FindRests(path, 0.7, 0.015);
  ASSERT_EQ(rests.size(), 1u);
  EXPECT_NEAR(rests[0].position.x(), 5, 1e-12);
  EXPECT_NEAR(rests[0].start_s, 2, 0.04);
}

TEST(CalibrationTest, ViewCoverageCountsTheRegionsTheWandWentThrough) {
  PinholeCamera cam;
  cam.width = 300;
  cam.height = 300;
  cam.fx = cam.fy = 150;
  cam.cx = cam.cy = 150;
  // At 1 m the image spans x and y in [-1, 1]: thirds end at +-1/3.
  const std::vector<Eigen::Vector3d> tips = {
      {0, 0, 1.0},        // centre, near
      {0.05, 0.05, 1.2},  // same region
      {0.8, 0.8, 1.0},    // top right, near
      {0, 0, 2.0},        // centre, middle
      {0, 0, 4.0},        // centre, far
      {5, 0, 1.0},        // outside the image
      {0, 0, 0.3},        // nearer than 0.5 m
  };
  EXPECT_DOUBLE_EQ(ViewCoverage(cam, tips), 4.0 / 27);
  EXPECT_DOUBLE_EQ(ViewCoverage(cam, {}), 0.0);
}

TEST(WorldFrameErrorTest, ATiltedShiftedFrameIsMeasuredAsSuch) {
  // Every sensor of thesis4 placed in a world tilted 2 degrees about x and
  // moved 3 cm along x and 4 cm up: a tilt of 2 degrees and an origin
  // 5 cm off, and the transform that undoes it.
  const Rig rig = *MakeRigPreset("thesis4");
  const Rigid3 calibrated_from_truth(
      Eigen::Quaterniond(
          Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(0.03, 0.04, 0));
  Calibration c;
  std::map<uint32_t, Rigid3> truth;
  for (const VirtualSensor& s : rig.sensors) {
    truth[s.id] = s.world_from_sensor;
    SensorCalibration sc;
    sc.sensor_id = s.id;
    sc.world_from_sensor = calibrated_from_truth * s.world_from_sensor;
    c.sensors.push_back(sc);
  }
  const WorldFrameError e = MeasureWorldFrame(c, truth);
  EXPECT_NEAR(e.tilt_deg, 2.0, 1e-9);
  EXPECT_NEAR(e.origin_m, calibrated_from_truth.Inverse().translation.norm(),
              1e-9);
  EXPECT_NEAR(e.origin_m, 0.05, 0.001);
  for (const SensorCalibration& sc : c.sensors) {
    const Eigen::Vector3d back =
        (e.truth_from_calibrated * sc.world_from_sensor).translation;
    EXPECT_LT((back - truth[sc.sensor_id].translation).norm(), 1e-9);
  }
}

TEST(CalibrationFileTest, RoundTripsAndNamesBadFields) {
  const Rig rig = *MakeRigPreset("thesis4");
  auto c = CalibrateWithWand(WandSamples(rig, WavedWandWithMarks(), 20, 5),
                             Cameras(rig));
  ASSERT_TRUE(c.ok());
  // As the calibration from people gives them.
  c->sensors[1].position_uncertainty_m = 0.0123;
  c->sensors[1].rotation_uncertainty_deg = 0.45;
  const auto dir = std::filesystem::temp_directory_path() / "trimo_calib_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "calibration.json";
  ASSERT_TRUE(WriteCalibrationFile(*c, path).ok());
  auto back = ReadCalibrationFile(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->method, c->method);
  EXPECT_EQ(back->world_frame, c->world_frame);
  EXPECT_EQ(back->world_frame_description, c->world_frame_description);
  ASSERT_EQ(back->sensors.size(), c->sensors.size());
  for (size_t i = 0; i < c->sensors.size(); ++i) {
    EXPECT_LT((back->sensors[i].world_from_sensor.translation -
               c->sensors[i].world_from_sensor.translation)
                  .norm(),
              1e-9);
    EXPECT_NEAR(back->sensors[i].residual_rms_m, c->sensors[i].residual_rms_m,
                1e-12);
    EXPECT_EQ(back->sensors[i].position_uncertainty_m.has_value(), i == 1);
  }
  EXPECT_NEAR(*back->sensors[1].position_uncertainty_m, 0.0123, 1e-12);
  EXPECT_NEAR(*back->sensors[1].rotation_uncertainty_deg, 0.45, 1e-12);
  {
    std::ofstream(dir / "bad.json") << R"({"format": "trimo-calibration",
      "version": 1, "method": "wand", "sensors": [{"sensor_id": 1}]})";
  }
  auto bad = ReadCalibrationFile(dir / "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("world_from_sensor"), std::string::npos)
      << bad.status().message();
  {
    std::ofstream(dir / "bad_method.json") << R"({"format": "trimo-calibration",
      "version": 2, "method": "magic", "world_frame": "floor-marks",
      "sensors": []})";
  }
  auto bad_method = ReadCalibrationFile(dir / "bad_method.json");
  ASSERT_FALSE(bad_method.ok());
  EXPECT_NE(bad_method.status().message().find("unknown \"method\" \"magic\""),
            std::string::npos)
      << bad_method.status().message();
  EXPECT_FALSE(ReadCalibrationFile(dir / "missing.json").ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trimo
