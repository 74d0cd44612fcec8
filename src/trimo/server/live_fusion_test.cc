#include "trimo/server/live_fusion.h"

#include <gtest/gtest.h>

#include "trimo/sim/body_model.h"
#include "trimo/sim/rig.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// What each sensor of `rig` would report of `pose` without noise.
BodyFrame ViewOf(const VirtualSensor& s, const JointPositions& pose,
                 int64_t t_ns) {
  BodyFrame f;
  f.sensor_id = SensorId{s.id};
  f.t_client_ns = t_ns;
  Body b;
  b.tracking_id = 1;
  const Rigid3 sensor_from_world = s.world_from_sensor.Inverse();
  for (int j = 0; j < kJointCount; ++j) {
    b.joints[static_cast<size_t>(j)] = {
        sensor_from_world * pose[static_cast<size_t>(j)],
        TrackingState::kTracked};
  }
  f.bodies.push_back(b);
  return f;
}

TEST(LiveFusionTest, FusesEachArrivalWithTheOthersNewestFrames) {
  const Rig rig = *MakeRigPreset("thesis4");
  LiveFusion fusion;
  for (const VirtualSensor& s : rig.sensors)
    fusion.SetSensor(s.id, s.world_from_sensor, s.camera);
  const JointPositions pose = StandingPose();
  std::optional<wire::FusedFrame> last;
  // Four sensors, 5 ms apart within one period.
  for (size_t k = 0; k < rig.sensors.size(); ++k) {
    const int64_t t = 1'000'000'000 + static_cast<int64_t>(k) * 5'000'000;
    last = fusion.Push(ViewOf(rig.sensors[k], pose, t), t);
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->t_server_ns(), t);
  }
  ASSERT_EQ(last->people_size(), 1);
  const wire::FusedPersonMsg& p = last->people(0);
  EXPECT_EQ(p.sensors(), 4u);
  // Noise-free views: the fused joints sit on the truth up to the bias
  // the fusion's error model takes out (a few cm toward each sensor).
  for (int j = 0; j < kJointCount; ++j) {
    ASSERT_TRUE(p.joints(j).valid());
    const Eigen::Vector3d got(p.joints(j).position().x(),
                              p.joints(j).position().y(),
                              p.joints(j).position().z());
    EXPECT_LT((got - pose[static_cast<size_t>(j)]).norm(), 0.05)
        << JointName(JointAt(j));
  }
  EXPECT_EQ(fusion.fused_frames(), 4u);
  EXPECT_EQ(fusion.RawBodies().size(), 4u);
}

TEST(LiveFusionTest, DropsLateAndOutOfOrderFramesAndCountsThem) {
  const Rig rig = *MakeRigPreset("thesis4");
  LiveFusion fusion;
  const VirtualSensor& a = rig.sensors[0];
  const VirtualSensor& b = rig.sensors[1];
  fusion.SetSensor(a.id, a.world_from_sensor, a.camera);
  fusion.SetSensor(b.id, b.world_from_sensor, b.camera);
  const JointPositions pose = StandingPose();
  const int64_t t0 = 2'000'000'000;
  ASSERT_TRUE(fusion.Push(ViewOf(a, pose, t0), t0));
  // The same sensor again, older: out of order.
  EXPECT_FALSE(fusion.Push(ViewOf(a, pose, t0 - 1000), t0 - 1000));
  // Another sensor's frame a whole period behind the newest: stale.
  const int64_t stale = t0 - SecondsToNanos(0.05);
  EXPECT_FALSE(fusion.Push(ViewOf(b, pose, stale), stale));
  EXPECT_EQ(fusion.dropped().at(a.id), 1u);
  EXPECT_EQ(fusion.dropped().at(b.id), 1u);
  // A sensor without a pose is not fused.
  const VirtualSensor& c = rig.sensors[2];
  EXPECT_FALSE(fusion.Push(ViewOf(c, pose, t0 + 1), t0 + 1));
  EXPECT_FALSE(fusion.HasSensor(c.id));
}

}  // namespace
}  // namespace trimo
