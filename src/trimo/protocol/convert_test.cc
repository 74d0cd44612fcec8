#include "trimo/protocol/convert.h"

#include <gtest/gtest.h>

#include <cmath>

namespace trimo {
namespace {

BodyFrame MakeFrame() {
  BodyFrame f;
  f.sensor_id = SensorId{4};
  f.t_client_ns = 123456789;
  f.sequence = 17;
  f.bodies.resize(2);
  for (size_t b = 0; b < 2; ++b) {
    f.bodies[b].tracking_id = 100 + b;
    for (int j = 0; j < kJointCount; ++j) {
      f.bodies[b].joints[j] = {
          Eigen::Vector3d(0.1 * j, -0.2 * static_cast<double>(b), 2.5),
          j % 3 == 0 ? TrackingState::kInferred : TrackingState::kTracked};
    }
  }
  return f;
}

TEST(Convert, BodyFrameRoundTrips) {
  const BodyFrame f = MakeFrame();
  wire::BodyFrame w;
  ToWire(f, &w);
  auto back = FromWire(w);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sensor_id, f.sensor_id);
  EXPECT_EQ(back->t_client_ns, f.t_client_ns);
  EXPECT_EQ(back->sequence, f.sequence);
  ASSERT_EQ(back->bodies.size(), 2u);
  for (size_t b = 0; b < 2; ++b) {
    EXPECT_EQ(back->bodies[b].tracking_id, f.bodies[b].tracking_id);
    for (int j = 0; j < kJointCount; ++j) {
      const auto& a = back->bodies[b].joints[j];
      const auto& e = f.bodies[b].joints[j];
      EXPECT_EQ(a.position_in_sensor, e.position_in_sensor);
      EXPECT_EQ(a.state, e.state);
    }
  }
}

TEST(Convert, WrongJointCountIsNamed) {
  wire::BodyFrame w;
  ToWire(MakeFrame(), &w);
  w.mutable_bodies(1)->mutable_joints()->RemoveLast();
  auto back = FromWire(w);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("body 1 has 24 joints"),
            std::string::npos)
      << back.status().message();
}

TEST(Convert, NanJointIsNamed) {
  wire::BodyFrame w;
  ToWire(MakeFrame(), &w);
  w.mutable_bodies(0)->mutable_joints(10)->mutable_position()->set_y(NAN);
  auto back = FromWire(w);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("WristRight"), std::string::npos)
      << back.status().message();
}

TEST(Convert, UnknownTrackingStateIsRefused) {
  wire::BodyFrame w;
  ToWire(MakeFrame(), &w);
  w.mutable_bodies(0)->mutable_joints(0)->set_state(
      static_cast<wire::TrackingState>(7));
  EXPECT_FALSE(FromWire(w).ok());
}

TEST(Convert, FloorPlaneRoundTripsAndGarbageIsRefused) {
  FloorPlane plane;
  plane.normal = Eigen::Vector3d(0.1, 0.98, -0.17).normalized();
  plane.offset_m = 1.25;
  plane.inliers = 4000;
  plane.rms_m = 0.004;
  wire::FloorPlane w;
  ToWire(plane, &w);
  const std::optional<FloorPlane> back = FromWire(w);
  ASSERT_TRUE(back);
  EXPECT_LT((back->normal - plane.normal).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(back->offset_m, 1.25);
  EXPECT_EQ(back->inliers, 4000);
  // A normal that is no direction, or a NaN, from a broken client.
  wire::FloorPlane zero = w;
  zero.mutable_normal()->set_x(0);
  zero.mutable_normal()->set_y(0);
  zero.mutable_normal()->set_z(0);
  EXPECT_FALSE(FromWire(zero));
  wire::FloorPlane nan = w;
  nan.set_offset_m(std::nan(""));
  EXPECT_FALSE(FromWire(nan));
}

TEST(Convert, DepthFrameSizeMustMatch) {
  wire::DepthFrame d;
  d.set_width(512);
  d.set_height(424);
  d.set_depth_mm(std::string(size_t{512} * 424 * 2, '\0'));
  EXPECT_TRUE(ValidateDepthFrame(d).ok());
  d.set_depth_mm(std::string(100, '\0'));
  const Status s = ValidateDepthFrame(d);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("434176"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace trimo
