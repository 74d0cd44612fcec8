// Calibration from people on the simulator's trackers: a person who walks
// places every sensor, with an uncertainty that covers its error; one who
// stands still is refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "trimo/calib/calibration.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

struct Session {
  Rig rig;
  std::vector<PointSample> samples;
  std::map<uint32_t, PinholeCamera> cameras;
};

// 20 s of `motion` seen by thesis4's trackers with `params`, as landmarks.
Session Landmarks(const std::string& motion, const SimulationParams& params) {
  Session out;
  auto rig = LoadRig("thesis4");
  auto source = LoadMotion(motion);
  EXPECT_TRUE(rig.ok() && source.ok());
  if (!rig.ok() || !source.ok()) return out;
  out.rig = *rig;
  Scene scene;
  PersonSpec person;
  person.motion = *source;
  scene.AddPerson(person);
  for (const VirtualSensor& s : out.rig.sensors) {
    out.cameras[s.id] = s.camera;
    SensorSimulator tracker(s, params, 7);
    for (int k = 0; k < 600; ++k) {
      const double t = k / 30.0;
      const BodyFrame f = tracker.Measure(scene, t);
      if (f.bodies.size() == 1)
        AppendSkeletonLandmarks(s.id, t, f.bodies[0], &out.samples);
    }
  }
  return out;
}

TEST(SkeletonCalibrationTest, RefusesAPersonWhoStandsStill) {
  const Session s = Landmarks("static", SimulationParams());
  ASSERT_FALSE(s.samples.empty());
  const auto c = CalibrateFromSkeletons(s.samples, s.cameras);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kFailedPrecondition);
  const std::string message(c.status().message());
  EXPECT_NE(message.find("did not walk"), std::string::npos) << message;
  EXPECT_NE(message.find("walk around the whole capture area"),
            std::string::npos)
      << message;
}

TEST(SkeletonCalibrationTest, AWalkPlacesEverySensorWithinItsUncertainty) {
  // Jitter only (no fixed per-view shift, which no data shows): the
  // jackknife's sigma is then all of the error, so each sensor's pose
  // lies within 4 sigma of the truth (and sigma is no bigger than the
  // error's size allows: under 5 cm, 1 deg).
  SimulationParams params = testing::QuietParams();
  params.skeleton.jitter_sigma_m = {0.01, 0.015, 0.02};
  const Session s = Landmarks("walk_arm_swing", params);
  const auto c = CalibrateFromSkeletons(s.samples, s.cameras);
  ASSERT_TRUE(c.ok()) << c.status().message();
  // Relative to sensor 1's pose, as the uncertainty is.
  const VirtualSensor& first = s.rig.sensors.front();
  const Rigid3 true_from_estimate =
      first.world_from_sensor * c->Find(first.id)->world_from_sensor.Inverse();
  for (const VirtualSensor& truth : s.rig.sensors) {
    const SensorCalibration* sc = c->Find(truth.id);
    ASSERT_TRUE(sc && sc->position_uncertainty_m &&
                sc->rotation_uncertainty_deg);
    const Rigid3 pose = true_from_estimate * sc->world_from_sensor;
    const double position = (pose.translation - truth.position()).norm();
    const double rotation =
        RotationAngleBetween(pose, truth.world_from_sensor) * 180 / M_PI;
    EXPECT_LT(*sc->position_uncertainty_m, 0.05) << truth.id;
    EXPECT_LT(*sc->rotation_uncertainty_deg, 1.0) << truth.id;
    // The uncertainty is relative to the solve's reference sensor, the
    // error relative to sensor 1: both sensors' sigmas add.
    const SensorCalibration* one = c->Find(first.id);
    EXPECT_LT(position, 4 * std::hypot(*sc->position_uncertainty_m,
                                       *one->position_uncertainty_m))
        << "sensor " << truth.id;
    EXPECT_LT(rotation, 4 * std::hypot(*sc->rotation_uncertainty_deg,
                                       *one->rotation_uncertainty_deg))
        << "sensor " << truth.id;
  }
}

// The sensors placed right relative to each other but in the first
// sensor's camera space: what a wand calibration gives without its floor
// marks.
Calibration InFirstSensorsSpace(const Rig& rig) {
  Calibration c;
  c.world_frame = WorldFrame::kReferenceSensor;
  const Rigid3 first_from_world =
      rig.sensors.front().world_from_sensor.Inverse();
  for (const VirtualSensor& s : rig.sensors) {
    SensorCalibration sc;
    sc.sensor_id = s.id;
    sc.intrinsics = s.camera;
    sc.world_from_sensor = first_from_world * s.world_from_sensor;
    c.sensors.push_back(sc);
  }
  return c;
}

// Levelled by a person walking the circle about the origin, with every
// error of the tracker model: up within the fallback's 1.5 degrees, the
// origin (the walk's centre, on the floor) within its 20 cm, and the
// sensors relative to each other untouched.
TEST(LevelWithPeopleTest, AWalkerGivesUpAndTheFloor) {
  const Session s = Landmarks("walk_arm_swing", SimulationParams());
  ASSERT_FALSE(s.samples.empty());
  Calibration c = InFirstSensorsSpace(s.rig);
  const Calibration before = c;
  ASSERT_TRUE(LevelWithPeople(s.samples, &c).ok());
  EXPECT_EQ(c.world_frame, WorldFrame::kPerson);
  EXPECT_NE(c.world_frame_description.find("no floor marks"),
            std::string::npos);
  std::map<uint32_t, Rigid3> truth;
  for (const VirtualSensor& v : s.rig.sensors)
    truth[v.id] = v.world_from_sensor;
  const WorldFrameError e = MeasureWorldFrame(c, truth);
  EXPECT_LT(e.tilt_deg, 1.5);
  EXPECT_LT(e.origin_m, 0.2);
  for (size_t a = 0; a < c.sensors.size(); ++a) {
    for (size_t b = a + 1; b < c.sensors.size(); ++b) {
      const auto relative = [&](const Calibration& k) {
        return (k.sensors[a].world_from_sensor.Inverse() *
                k.sensors[b].world_from_sensor)
            .translation;
      };
      EXPECT_NEAR((relative(c) - relative(before)).norm(), 0, 1e-9);
    }
  }
}

TEST(LevelWithPeopleTest, NobodyInViewLeavesTheCalibrationAsItIs) {
  auto rig = LoadRig("thesis4");
  ASSERT_TRUE(rig.ok());
  Calibration c = InFirstSensorsSpace(*rig);
  const Status level = LevelWithPeople({}, &c);
  EXPECT_EQ(level.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(std::string(level.message()).find("nothing to level"),
            std::string::npos)
      << level.message();
  EXPECT_EQ(c.world_frame, WorldFrame::kReferenceSensor);
  EXPECT_TRUE(c.sensors.front().world_from_sensor.translation.isZero());
}

}  // namespace
}  // namespace trimo
