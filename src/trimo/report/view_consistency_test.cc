#include "trimo/report/view_consistency.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "trimo/protocol/convert.h"
#include "trimo/skeleton/motion_clip.h"

namespace trimo {
namespace {

using ::testing::HasSubstr;

// 25 points spread over a body's size, walking along x.
JointPositions WorldJoints(int frame) {
  JointPositions p{};
  for (int j = 0; j < kJointCount; ++j) {
    p[j] = Eigen::Vector3d(0.3 * std::sin(j * 1.3) + 0.01 * frame,
                           0.1 + 0.07 * j, 0.25 * std::cos(j * 0.7));
  }
  return p;
}

struct Session {
  RecordingContents rec;
  Rigid3 world_from_1, world_from_2;
  Eigen::Vector3d shift_in_2;  // what sensor 2's tracker adds, its space
};

// Two sensors 90 degrees apart see one person for 100 frames (sensor 2
// every other one), both stamped on one clock; sensor 2 reports every
// joint `shift_in_2` off. With `truth`, the recording has the true poses.
Session MakeSession(bool truth) {
  Session s;
  s.world_from_1 = LookAt({0, 1, 3}, {0, 1, 0});
  s.world_from_2 = LookAt({3, 1, 0}, {0, 1, 0});
  s.shift_in_2 = {0.03, 0, 0};
  if (truth) {
    for (auto [id, pose] :
         {std::pair{1u, s.world_from_1}, std::pair{2u, s.world_from_2}}) {
      wire::RecordEntry e;
      e.mutable_sensor_truth()->set_sensor_id(id);
      ToWire(pose, e.mutable_sensor_truth()->mutable_world_from_sensor());
      s.rec.entries.push_back(e);
    }
  }
  for (int k = 0; k < 100; ++k) {
    const JointPositions world = WorldJoints(k);
    for (uint32_t id : {1u, 2u}) {
      if (id == 2 && k % 2) continue;
      const Rigid3 sensor_from_world =
          (id == 1 ? s.world_from_1 : s.world_from_2).Inverse();
      BodyFrame f;
      f.sensor_id = SensorId{id};
      f.t_client_ns = k * 33'333'333LL + (id == 2 ? 2'000'000 : 0);
      f.sequence = static_cast<uint64_t>(k);
      Body b;
      b.tracking_id = 100 + id;
      for (JointType j : AllJoints()) {
        b.joints[j].position_in_sensor =
            sensor_from_world * world[j] +
            (id == 2 ? s.shift_in_2 : Eigen::Vector3d::Zero());
        b.joints[j].state = TrackingState::kTracked;
      }
      f.bodies = {b};
      wire::RecordEntry e;
      e.set_sensor_id(id);
      ToWire(f, e.mutable_message()->mutable_body_frame());
      s.rec.entries.push_back(e);
    }
  }
  return s;
}

TEST(ViewConsistencyTest, TheTrackersOwnDisagreementIsWhatTheFitLeaves) {
  const Session s = MakeSession(/*truth=*/true);
  auto v = MeasureViewConsistency(s.rec, std::nullopt);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->poses, "the simulator's true poses");
  ASSERT_EQ(v->pairs.size(), 1u);
  const PairAgreement& p = v->pairs[0];
  EXPECT_EQ(p.pairs, 50u * kJointCount);
  // With the true poses every pair is the tracker's 3 cm apart; a rigid
  // fit between the views takes the constant shift out.
  EXPECT_NEAR(p.median_m, 0.03, 1e-9);
  EXPECT_NEAR(p.p90_m, 0.03, 1e-9);
  EXPECT_LT(p.fit_median_m, 1e-6);
  ASSERT_EQ(v->joints.size(), static_cast<size_t>(kJointCount));
  EXPECT_NEAR(v->joints[3].median_m, 0.03, 1e-9);
  ASSERT_EQ(v->sensors.size(), 2u);
  EXPECT_DOUBLE_EQ(v->sensors[0].in_view_share, 1.0);
  EXPECT_NEAR(v->sensors[1].in_view_share, 0.5, 1e-9);
}

TEST(ViewConsistencyTest, ACalibrationsErrorAddsToTheDisagreement) {
  const Session s = MakeSession(/*truth=*/false);
  Calibration c;
  SensorCalibration c1, c2;
  c1.sensor_id = 1;
  c1.world_from_sensor = s.world_from_1;
  c1.position_uncertainty_m = 0;
  c2.sensor_id = 2;
  c2.world_from_sensor = s.world_from_2;
  const Eigen::Vector3d error(0, 0.05, 0);  // sensor 2 placed 5 cm high
  c2.world_from_sensor.translation += error;
  c2.position_uncertainty_m = 0.012;
  c2.rotation_uncertainty_deg = 0.3;
  c.sensors = {c1, c2};
  auto v = MeasureViewConsistency(s.rec, c);
  ASSERT_TRUE(v.ok()) << v.status().message();
  // Every pair: sensor 2's point lands at the true one plus its shift in
  // the world plus the pose's error.
  const double want = (s.world_from_2.rotation * s.shift_in_2 + error).norm();
  EXPECT_NEAR(v->pairs[0].median_m, want, 1e-9);
  EXPECT_LT(v->pairs[0].fit_median_m, 1e-6);
  EXPECT_GT(v->worst_ratio, 1e3);
  EXPECT_EQ(v->sensors[1].position_uncertainty_m, 0.012);
  EXPECT_EQ(v->sensors[1].rotation_uncertainty_deg, 0.3);
}

// Fused frames say whose views each person was fused from: of 4 fused
// people's frames, sensor 1 is in 3, sensor 2 in 2.
TEST(ViewConsistencyTest, EachSensorsShareOfTheFusedFrames) {
  Session s = MakeSession(/*truth=*/true);
  auto v = MeasureViewConsistency(s.rec, std::nullopt);
  ASSERT_TRUE(v.ok()) << v.status().message();
  AddFusedShares(s.rec, &*v);
  EXPECT_FALSE(v->sensors[0].fused_share.has_value());  // none fused
  RecordingContents fused;
  const std::vector<std::vector<uint32_t>> views = {{1, 2}, {1}};
  for (const auto& frame_views : {views, std::vector<std::vector<uint32_t>>{
                                             {1}, {2}}}) {
    wire::RecordEntry e;
    for (const auto& ids : frame_views) {
      wire::FusedPersonMsg* p = e.mutable_fused()->add_people();
      for (uint32_t id : ids) p->add_view_sensor_ids(id);
    }
    fused.entries.push_back(e);
  }
  AddFusedShares(fused, &*v);
  ASSERT_TRUE(v->sensors[0].fused_share.has_value());
  EXPECT_DOUBLE_EQ(*v->sensors[0].fused_share, 0.75);
  EXPECT_DOUBLE_EQ(*v->sensors[1].fused_share, 0.5);
}

TEST(ViewConsistencyTest, WithoutPosesItSaysWhatToGive) {
  const Session s = MakeSession(/*truth=*/false);
  auto v = MeasureViewConsistency(s.rec, std::nullopt);
  ASSERT_FALSE(v.ok());
  EXPECT_THAT(v.status().message(), HasSubstr("give a calibration file"));
}

}  // namespace
}  // namespace trimo
