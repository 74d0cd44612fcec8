#include "trimo/calib/wand_detect.h"

#include <gtest/gtest.h>

#include "trimo/sim/body_model.h"
#include "trimo/sim/depth_render.h"
#include "trimo/sim/test_scenes.h"

namespace trimo {
namespace {

DepthMapView View(const DepthImage& img) {
  return {img.width, img.height, img.depth_mm};
}

Scene WandScene(const Eigen::Vector3d& tip, bool with_person) {
  Scene scene = with_person ? testing::OnePersonScene(StandingPose()) : Scene();
  WandSpec wand;
  wand.tip_centre = tip;
  wand.enter_s = 1.0;  // background frames before
  scene.SetWand(wand);
  return scene;
}

// The tip's true centre in the sensor's camera space.
Eigen::Vector3d TrueTip(const VirtualSensor& s, const Scene& scene, double t) {
  return s.world_from_sensor.Inverse() * scene.wand()->TipAt(t);
}

TEST(WandDetectorTest, FindsTheTipAmongClutterAndAPerson) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5});
  // Beside the person, at about 2.1 m.
  const Scene scene = WandScene({0.6, 1.3, 0.5}, /*with_person=*/true);
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(7);
  WandDetector detector(sensor.camera, WandGeometry());
  for (int i = 0; i < 10; ++i) {
    const DepthImage bg = renderer.Render(scene, 0.1 * i, rng);
    detector.AddBackground(View(bg));
  }
  double error_sum = 0;
  const int frames = 20;
  for (int i = 0; i < frames; ++i) {
    const double t = 2.0 + 0.033 * i;
    const DepthImage img = renderer.Render(scene, t, rng);
    const WandDetection d = detector.Detect(View(img));
    ASSERT_TRUE(d.found) << d.why_not;
    EXPECT_GT(d.quality, 0.5);
    error_sum += (d.tip_in_sensor - TrueTip(sensor, scene, t)).norm();
  }
  // The target of the calibration issue: 5 mm mean error.
  EXPECT_LT(error_sum / frames, 0.005);
}

TEST(WandDetectorTest, SaysWhyWhenTheWandIsNotThere) {
  const VirtualSensor sensor = testing::SensorAt({0, 1.0, 2.5});
  const Scene scene = testing::OnePersonScene(StandingPose());
  DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
  std::mt19937_64 rng(3);
  WandDetector detector(sensor.camera, WandGeometry());
  Scene empty;
  for (int i = 0; i < 5; ++i)
    detector.AddBackground(View(renderer.Render(empty, 0, rng)));
  const WandDetection d = detector.Detect(View(renderer.Render(scene, 0, rng)));
  EXPECT_FALSE(d.found);
  EXPECT_FALSE(d.why_not.empty());
}

TEST(WandDetectorTest, OptionsNameTheBadValue) {
  WandDetector::Options o;
  EXPECT_TRUE(o.Check().ok());
  o.min_quality = 1.5;
  EXPECT_EQ(o.Check().message(), "option min_quality is 1.5, not in [0, 1]");
  o = WandDetector::Options();
  o.min_pixels = 2;
  EXPECT_EQ(o.Check().message(), "option min_pixels is 2, not in [4, inf)");
}

TEST(ThesisWandTest, OptionsNameTheBadValue) {
  ThesisWandOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.wand_diameter_m = 0;
  EXPECT_EQ(o.Check().message(),
            "option wand_diameter_m is 0, not in (0, 0.5]");
}

TEST(WandDetectorTest, RejectsAMisSizedImage) {
  WandDetector detector{PinholeCamera(), WandGeometry()};
  std::vector<uint16_t> small(size_t{100} * 100, 1000);
  const WandDetection d = detector.Detect({100, 100, small});
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.why_not.find("size"), std::string::npos);
}

TEST(ThesisWandTest, FindsTheNearestObjectInAnOpenSpace) {
  // The thesis's setting: its wand, a plain stick 3.5 cm thick, held
  // upright as the nearest thing in view.
  const VirtualSensor sensor = testing::SensorAt({0, 1.1, 2.0});
  RoomSpec open;
  open.walls = false;
  open.floor = false;
  Scene scene;
  WandSpec stick;
  stick.tip_radius_m = 0;
  stick.shaft_length_m = 0.3;
  stick.tip_centre = {0, 1.25, 0};
  stick.rests.push_back({stick.tip_centre, 0, 1e9, -Eigen::Vector3d::UnitY()});
  scene.SetWand(stick);
  DepthRenderer renderer(sensor, open, DepthNoiseParams());
  std::mt19937_64 rng(5);
  const DepthImage img = renderer.Render(scene, 2.0, rng);
  const WandDetection d = DetectWandThesis(View(img));
  ASSERT_TRUE(d.found) << d.why_not;
  // The stick's centre, on its axis.
  const Eigen::Vector3d truth =
      sensor.world_from_sensor.Inverse() * Eigen::Vector3d(0, 1.25 - 0.15, 0);
  // Eq. 3.7 assumes the principal point at (256, 212); this sensor's is at
  // (254.9, 205.4), so the model puts the stick higher by the depth times
  // the tangent of 60 deg x 6.6 / 424 (3.3 cm at 2 m) and right by a
  // millimetre.
  const double depth = d.tip_in_sensor.z();
  const double expected_y =
      -depth * std::tan(60 * M_PI / 180 * (sensor.camera.cy - 212) / 424);
  EXPECT_NEAR(d.tip_in_sensor.y() - truth.y(), expected_y, 0.006);
  EXPECT_NEAR(d.tip_in_sensor.x(), truth.x(), 0.006);
  // Depth: the near surface (one stick radius, 1.75 cm, in front of the
  // axis) plus the box width (eq. 3.8): at least 1.75 cm too far, more as
  // lateral noise (1.6 px, 9 mm at 2 m) widens the box by a few pixels.
  const double dz = d.tip_in_sensor.z() - truth.z();
  EXPECT_GT(dz, 0.0175 - 0.004);
  EXPECT_LT(dz, 0.0175 + 0.04);
}

TEST(ThesisWandTest, EmptyImageIsNotFound) {
  std::vector<uint16_t> none(size_t{512} * 424, 0);
  const WandDetection d = DetectWandThesis({512, 424, none});
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.why_not, "nothing in range");
}

TEST(ThesisWandTest, CombineDropsTheMeasurementThatDisagrees) {
  std::vector<WandDetection> m(5);
  for (auto& d : m) {
    d.found = true;
    d.tip_in_sensor = {0.1, 0.2, 2.0};
  }
  m[2].tip_in_sensor = {0.5, 0.2, 2.0};
  const WandDetection c = CombineThesisMeasurements(m, 0.02);
  ASSERT_TRUE(c.found);
  EXPECT_NEAR((c.tip_in_sensor - Eigen::Vector3d(0.1, 0.2, 2.0)).norm(), 0,
              1e-12);
  EXPECT_DOUBLE_EQ(c.quality, 0.8);
}

}  // namespace
}  // namespace trimo
namespace trimo {
namespace {

// The floor in the background of a cluttered room, as the true pose puts
// it: world y = 0 seen from the sensor.
TEST(WandDetectorTest, FindsTheFloorInTheBackground) {
  for (double h : {1.0, 2.2}) {
    VirtualSensor sensor;
    sensor.world_from_sensor = LookAt({0.5, h, 2.8}, {0, 0.8, 0});
    DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
    std::mt19937_64 rng(9);
    WandDetector detector(sensor.camera, WandGeometry());
    EXPECT_FALSE(detector.floor().has_value());
    for (int i = 0; i < 10; ++i)
      detector.AddBackground(View(renderer.Render(Scene(), 0.1 * i, rng)));
    ASSERT_TRUE(detector.floor().has_value()) << "sensor height " << h;
    const Eigen::Vector3d up_in_sensor =
        sensor.world_from_sensor.rotation.inverse() * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d n = detector.floor()->head<3>();
    // Millimetre depth noise over thousands of floor pixels: a few
    // hundredths of a degree and a millimetre.
    EXPECT_LT(std::acos(std::min(1.0, n.dot(up_in_sensor))) * 180 / M_PI, 0.1)
        << "sensor height " << h;
    EXPECT_NEAR((*detector.floor())[3], h, 0.002) << "sensor height " << h;
  }
}

// Far off the shaft is a few pixels wide and lateral noise breaks it into
// pieces; the tip, not a piece or the shaft's bare end, is what is found.
TEST(WandDetectorTest, FindsTheTipThreeAndAHalfMetresAway) {
  RoomSpec open;
  open.walls = false;
  open.floor = false;
  VirtualSensor sensor;
  sensor.world_from_sensor = LookAt({0, 1, 0}, {0, 1, 5});
  Scene scene;
  WandSpec wand;
  wand.tip_centre = {0.6, 1.0, 3.45};
  wand.enter_s = 1.0;
  scene.SetWand(wand);
  DepthRenderer renderer(sensor, open, DepthNoiseParams());
  std::mt19937_64 rng(11);
  WandDetector detector(sensor.camera, WandGeometry());
  for (int i = 0; i < 5; ++i)
    detector.AddBackground(View(renderer.Render(scene, 0.1 * i, rng)));
  int found = 0;
  double worst = 0, sum = 0;
  for (int i = 0; i < 30; ++i) {
    const double t = 2.0 + 0.066 * i;
    const WandDetection d =
        detector.Detect(View(renderer.Render(scene, t, rng)));
    if (!d.found) continue;
    ++found;
    const double e = (d.tip_in_sensor - TrueTip(sensor, scene, t)).norm();
    sum += e;
    worst = std::max(worst, e);
  }
  EXPECT_GE(found, 15);
  // The tip covers a disk 4 px in radius, with 1.6 px of lateral noise:
  // a centimetre in the worst frame; the shaft's end is 0.8 m away.
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(sum / found, 0.012);
}

// A floor mark: the tip set on the floor, the shaft upright.
TEST(WandDetectorTest, FindsTheTipRestingOnTheFloor) {
  for (double h : {1.0, 2.0}) {
    VirtualSensor sensor;
    sensor.world_from_sensor = LookAt({0, h, 2.6}, {0, 1.0, 0});
    Scene scene;
    WandSpec wand;
    wand.enter_s = 1.0;
    wand.rests.push_back({{0, 0.04, 0}, 0, 1e9, Eigen::Vector3d::UnitY()});
    scene.SetWand(wand);
    DepthRenderer renderer(sensor, RoomSpec::WithClutter(), DepthNoiseParams());
    std::mt19937_64 rng(7);
    WandDetector detector(sensor.camera, WandGeometry());
    for (int i = 0; i < 10; ++i)
      detector.AddBackground(View(renderer.Render(scene, 0.1 * i, rng)));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int i = 0; i < 20; ++i) {
      const WandDetection d =
          detector.Detect(View(renderer.Render(scene, 2.0, rng)));
      if (!d.found) continue;
      sum += sensor.world_from_sensor * d.tip_in_sensor -
             Eigen::Vector3d(0, 0.04, 0);
      ++n;
    }
    // Seen from above, the floor hides part of the tip in half the frames.
    ASSERT_GE(n, 8) << "sensor height " << h;
    // The floor marks fix the world frame: the 5 mm target.
    EXPECT_LT((sum / n).norm(), 0.005) << "sensor height " << h;
  }
}
}  // namespace
}  // namespace trimo
