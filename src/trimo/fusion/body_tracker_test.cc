#include "trimo/fusion/body_tracker.h"

#include <gtest/gtest.h>

#include <random>

#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/test_scenes.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

TEST(JointFilter, AveragesNoiseAndFollowsConstantVelocity) {
  // A joint that really moves at constant velocity: little process noise.
  JointFilterOptions o;
  o.acceleration_sigma = 1.0;
  JointFilter f;
  std::mt19937 rng(3);
  const double sigma = 0.02;
  std::normal_distribution<double> n(0, sigma);
  const Eigen::Vector3d p0(0, 1, 0), v(0.8, 0, -0.3);
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * sigma * sigma;
  double sum2 = 0;
  int count = 0;
  // Four sensors at 30 Hz with different phases: 120 views a second.
  for (int k = 0; k < 1200; ++k) {
    const double t = k / 120.0 + 0.001 * (k % 4);
    const Eigen::Vector3d truth = p0 + v * t;
    f.Update(t, truth + Eigen::Vector3d(n(rng), n(rng), n(rng)), r, o);
    if (k > 240) {
      sum2 += (f.PositionAt(t) - truth).squaredNorm();
      ++count;
    }
  }
  const double rmse = std::sqrt(sum2 / count);
  // Each view has a 3D error of sigma sqrt(3) = 3.5 cm; filtered, well
  // under a third of that.
  EXPECT_LT(rmse, 0.33 * sigma * std::sqrt(3.0));
  // And it predicts ahead along the velocity.
  const double t_end = 1199 / 120.0 + 0.003;
  EXPECT_LT((f.PositionAt(t_end + 0.1) - (p0 + v * (t_end + 0.1))).norm(),
            0.03);
}

TEST(JointFilter, GatesOutliersAndRestartsWhenTheJointJumps) {
  const JointFilterOptions o;
  JointFilter f;
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * 1e-4;
  for (int k = 0; k < 60; ++k) f.Update(k / 30.0, {0, 1, 0}, r, o);
  EXPECT_FALSE(f.Update(2.0, {1, 1, 0}, r, o));  // one wild view
  EXPECT_LT((f.PositionAt(2.0) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-3);
  // The joint really moved: the filter follows within a few frames, by
  // its growing uncertainty or by a restart.
  for (int k = 1; k <= 12; ++k) f.Update(2.0 + k / 30.0, {1, 1, 0}, r, o);
  EXPECT_LT((f.PositionAt(2.4) - Eigen::Vector3d(1, 1, 0)).norm(), 0.02);
  // A late view (older than the state) does not break it.
  f.Update(2.1, {1, 1, 0}, r, o);
  EXPECT_TRUE(f.PositionAt(2.5).allFinite());
}

TEST(BodyTracker, AddsNoErrorToFrameByFrameFusionOnAStandingPerson) {
  Scene scene = testing::OnePersonScene(StandingPose());
  const Rig rig = *MakeRigPreset("thesis4");
  std::vector<SensorSimulator> sims;
  for (const VirtualSensor& s : rig.sensors)
    sims.emplace_back(s, SimulationParams(), 5);
  std::vector<std::vector<SimulatedBodyFrame>> frames(sims.size());
  for (size_t k = 0; k < sims.size(); ++k)
    sims[k].RunUntil(scene, SecondsToNanos(2.0), &frames[k]);
  BodyTracker tracker;
  const JointPositions truth = StandingPose();
  double last_single = 0, last_t = 0;
  for (size_t f = 0; f + 1 < frames[0].size() && f < 55; ++f) {
    std::vector<BodyView> views;
    for (size_t k = 0; k < sims.size(); ++k) {
      if (f >= frames[k].size() || frames[k][f].frame.bodies.empty()) continue;
      views.push_back({rig.sensors[k].id, rig.sensors[k].world_from_sensor,
                       rig.sensors[k].camera, &frames[k][f].frame.bodies[0],
                       NanosToSeconds(frames[k][f].t_true_ns)});
    }
    tracker.Update(views);
    const FusedBody once = FuseBody(views, FusionOptions());
    last_single = (once.joints[Index(JointType::kWristLeft)].position -
                   truth[Index(JointType::kWristLeft)])
                      .norm();
    last_t = views.back().t_s;
  }
  const auto pose = tracker.PoseAt(last_t);
  ASSERT_TRUE(pose.has_value());
  // A tracker's error is mostly slow (viewpoint offsets, drifts): filtering
  // over time cannot take it out, and must not add to it. At the newest
  // views' time the tracker is within a centimetre of the frame-by-frame
  // fusion of those views (the white jitter it smooths is millimetres).
  EXPECT_LT(((*pose)[Index(JointType::kWristLeft)] -
             truth[Index(JointType::kWristLeft)])
                .norm(),
            last_single + 0.01);
}

}  // namespace
}  // namespace trimo
