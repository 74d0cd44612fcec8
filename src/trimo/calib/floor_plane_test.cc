#include "trimo/calib/floor_plane.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "trimo/calib/world_frame_error.h"
#include "trimo/sim/body_model.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

double DegreesBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) *
         180 / M_PI;
}

// The true floor (world y = 0) in a sensor's camera space.
FloorPlane TrueFloor(const VirtualSensor& s) {
  FloorPlane f;
  f.normal =
      s.world_from_sensor.rotation.conjugate() * Eigen::Vector3d::UnitY();
  f.offset_m = s.world_from_sensor.translation.y();
  return f;
}

FloorPlane FitRendered(const VirtualSensor& sensor, const Scene& scene,
                       uint64_t seed) {
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(seed);
  const DepthImage img = renderer.Render(scene, 0, rng);
  auto plane =
      FitFloorPlane({img.width, img.height, img.depth_mm}, sensor.camera);
  EXPECT_TRUE(plane.ok()) << plane.status().message();
  return plane.ok() ? *plane : FloorPlane{};
}

TEST(FloorPlaneTest, FindsTheFloorBesideAPersonWallsAndBoxes) {
  // Every sensor of the thesis's rig, a person standing in the middle:
  // the plane's tilt and height against the rendered room's floor. Kinect
  // v2 depth noise is a few mm at 2-4 m over thousands of floor pixels, so
  // the fit is good to a tenth of a degree and a few millimetres; the
  // bounds leave the noise's worst draws room.
  const auto rig = MakeRigPreset("thesis4");
  ASSERT_TRUE(rig.ok());
  const Scene scene = testing::OnePersonScene(StandingPose());
  for (const VirtualSensor& s : rig->sensors) {
    const FloorPlane fit = FitRendered(s, scene, 7 + s.id);
    const FloorPlane truth = TrueFloor(s);
    EXPECT_LT(DegreesBetween(fit.normal, truth.normal), 0.3) << s.id;
    EXPECT_NEAR(fit.offset_m, truth.offset_m, 0.01) << s.id;
    EXPECT_GT(fit.inliers, 500) << s.id;
    EXPECT_LT(fit.rms_m, 0.015) << s.id;
  }
}

TEST(FloorPlaneTest, SaysSoWhenNoFloorIsInView) {
  // A sensor 1.5 m up, 1 m from a wall and looking level at it: the floor
  // would show from 2.6 m on, behind the wall.
  VirtualSensor s;
  s.world_from_sensor = LookAt({0, 1.5, 2.5}, {0, 1.5, 3.5});
  DepthRenderer renderer(s, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(1);
  const DepthImage img = renderer.Render(Scene(), 0, rng);
  const auto plane =
      FitFloorPlane({img.width, img.height, img.depth_mm}, s.camera);
  ASSERT_FALSE(plane.ok());
  EXPECT_NE(plane.status().message().find("no floor in view"),
            std::string::npos)
      << plane.status().message();
  // A malformed image is named as such.
  const std::vector<uint16_t> short_image(10, 1000);
  EXPECT_FALSE(FitFloorPlane({512, 424, short_image}, s.camera).ok());
}

TEST(FloorPlaneTest, LevelsACalibrationInACameraFrameOntoTheFloor) {
  // A calibration in sensor 1's camera space (the marks not found), its
  // sensors placed exactly relative to each other; each sensor's fitted
  // floor levels it. Up within 0.3 degrees (the fit's error, averaged over
  // four views); the origin on the floor where the views cross, which for
  // this rig is within 20 cm of the room's centre (the marks' origin).
  const auto rig = MakeRigPreset("thesis4");
  ASSERT_TRUE(rig.ok());
  const Scene scene = testing::OnePersonScene(StandingPose());
  Calibration c;
  c.world_frame = WorldFrame::kReferenceSensor;
  const Rigid3 ref_from_world =
      rig->sensors.front().world_from_sensor.Inverse();
  std::map<uint32_t, Rigid3> truth;
  std::map<uint32_t, FloorPlane> planes;
  for (const VirtualSensor& s : rig->sensors) {
    SensorCalibration sc;
    sc.sensor_id = s.id;
    sc.world_from_sensor = ref_from_world * s.world_from_sensor;
    c.sensors.push_back(sc);
    truth[s.id] = s.world_from_sensor;
    planes[s.id] = FitRendered(s, scene, 20 + s.id);
  }
  // One sensor's plane is wrong (it took a table for the floor): left out.
  planes[rig->sensors.back().id].offset_m += 0.7;
  const WorldFrameError before = MeasureWorldFrame(c, truth);
  // The reference sensor's own space: its origin 2 m out, 1 m up.
  EXPECT_GT(before.origin_m, 1.5);
  ASSERT_TRUE(LevelWithFloorPlanes(planes, &c).ok());
  EXPECT_EQ(c.world_frame, WorldFrame::kFloorPlane);
  const WorldFrameError after = MeasureWorldFrame(c, truth);
  EXPECT_LT(after.tilt_deg, 0.3);
  EXPECT_LT(after.origin_m, 0.2);
  EXPECT_NE(c.world_frame_description.find(
                fmt::format("not sensor {}", rig->sensors.back().id)),
            std::string::npos)
      << c.world_frame_description;
  // The floor is at height 0: every sensor's height is its true one.
  for (const SensorCalibration& s : c.sensors)
    EXPECT_NEAR(s.world_from_sensor.translation.y(),
                truth[s.sensor_id].translation.y(), 0.01)
        << s.sensor_id;
  // No plane from a placed sensor: an error, the calibration as it was.
  Calibration untouched = c;
  EXPECT_FALSE(LevelWithFloorPlanes({{99, FloorPlane{}}}, &untouched).ok());
  EXPECT_EQ(untouched.world_frame, WorldFrame::kFloorPlane);
  // Two planes 10 degrees apart: neither is believed.
  const uint32_t a = rig->sensors[0].id, b = rig->sensors[1].id;
  std::map<uint32_t, FloorPlane> two = {{a, planes[a]}, {b, planes[b]}};
  two[b].normal = Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                  two[b].normal;
  const Calibration before_two = untouched;
  const Status disagree = LevelWithFloorPlanes(two, &untouched);
  EXPECT_FALSE(disagree.ok());
  EXPECT_NE(disagree.message().find("disagree"), std::string::npos)
      << disagree.message();
  EXPECT_EQ(untouched.sensors.front().world_from_sensor.translation,
            before_two.sensors.front().world_from_sensor.translation);
}

TEST(FloorPlaneTest, WithoutFloorOrPeopleTheCameraFrameSaysWhy) {
  Calibration c;
  c.world_frame = WorldFrame::kReferenceSensor;
  c.world_frame_description = "sensor 1's camera space";
  SensorCalibration s;
  s.sensor_id = 1;
  c.sensors.push_back(s);
  LevelWithoutFloorMarks({}, {}, &c);
  EXPECT_EQ(c.world_frame, WorldFrame::kReferenceSensor);
  EXPECT_NE(c.world_frame_description.find("not levelled by the floor (no "
                                           "placed sensor's depth images"),
            std::string::npos)
      << c.world_frame_description;
  EXPECT_NE(c.world_frame_description.find("nor by people (no sensor saw"),
            std::string::npos)
      << c.world_frame_description;
  // A frame the floor marks gave is never touched.
  Calibration marked = c;
  marked.world_frame = WorldFrame::kFloorMarks;
  LevelWithoutFloorMarks({{1, FloorPlane{}}}, {}, &marked);
  EXPECT_EQ(marked.world_frame, WorldFrame::kFloorMarks);
}

}  // namespace
}  // namespace trimo
