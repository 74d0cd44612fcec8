#include "trimo/protocol/convert.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace trimo {

void ToWire(const BodyFrame& frame, wire::BodyFrame* out) {
  out->Clear();
  out->set_sensor_id(frame.sensor_id.value);
  out->set_t_client_ns(frame.t_client_ns);
  out->set_sequence(frame.sequence);
  for (const Body& body : frame.bodies) {
    wire::Body* b = out->add_bodies();
    b->set_tracking_id(body.tracking_id);
    for (const JointObservation& joint : body.joints) {
      wire::Joint* j = b->add_joints();
      j->mutable_position()->set_x(joint.position_in_sensor.x());
      j->mutable_position()->set_y(joint.position_in_sensor.y());
      j->mutable_position()->set_z(joint.position_in_sensor.z());
      j->set_state(static_cast<wire::TrackingState>(joint.state));
    }
  }
}

StatusOr<BodyFrame> FromWire(const wire::BodyFrame& frame) {
  BodyFrame result;
  result.sensor_id = SensorId{frame.sensor_id()};
  result.t_client_ns = frame.t_client_ns();
  result.sequence = frame.sequence();
  if (frame.bodies_size() > kMaxBodies) {
    return InvalidArgumentError(
        fmt::format("body frame {} has {} bodies, at most {} allowed",
                    frame.sequence(), frame.bodies_size(), kMaxBodies));
  }
  result.bodies.resize(static_cast<size_t>(frame.bodies_size()));
  for (int b = 0; b < frame.bodies_size(); ++b) {
    const wire::Body& in = frame.bodies(b);
    if (in.joints_size() != kJointCount) {
      return InvalidArgumentError(
          fmt::format("body frame {}: body {} has {} joints, expected {}",
                      frame.sequence(), b, in.joints_size(), kJointCount));
    }
    Body& body = result.bodies[static_cast<size_t>(b)];
    body.tracking_id = in.tracking_id();
    for (int j = 0; j < kJointCount; ++j) {
      const wire::Joint& joint = in.joints(j);
      const auto state = TrackingStateFromInt(static_cast<int>(joint.state()));
      if (!state) {
        return InvalidArgumentError(fmt::format(
            "body frame {}: body {} joint {} has unknown tracking state {}",
            frame.sequence(), b, JointName(JointAt(j)),
            static_cast<int>(joint.state())));
      }
      body.joints[j] = {
          Eigen::Vector3d(joint.position().x(), joint.position().y(),
                          joint.position().z()),
          *state};
    }
  }
  TRIMO_RETURN_IF_ERROR(ValidateBodyFrame(result));
  return result;
}

Status ValidateDepthFrame(const wire::DepthFrame& frame) {
  if (frame.width() == 0 || frame.height() == 0 || frame.width() > 8192 ||
      frame.height() > 8192) {
    return InvalidArgumentError(
        fmt::format("depth frame {} has implausible size {} x {}",
                    frame.sequence(), frame.width(), frame.height()));
  }
  const uint64_t expected =
      uint64_t{frame.width()} * uint64_t{frame.height()} * 2;
  if (frame.depth_mm().size() != expected) {
    return InvalidArgumentError(fmt::format(
        "depth frame {} of {} x {} pixels carries {} bytes, expected {}",
        frame.sequence(), frame.width(), frame.height(),
        frame.depth_mm().size(), expected));
  }
  return Status::Ok();
}

void ToWire(const WandDetection& d, wire::WandObservation* out) {
  out->set_found(d.found);
  if (!d.found) return;
  SetVec3(d.tip_in_sensor, out->mutable_tip_in_sensor());
  out->set_quality(d.quality);
  out->set_pixel_count(static_cast<uint32_t>(d.pixel_count));
  out->set_pixel_u(d.pixel_u);
  out->set_pixel_v(d.pixel_v);
}

void ToWire(const FloorPlane& plane, wire::FloorPlane* out) {
  SetVec3(plane.normal, out->mutable_normal());
  out->set_offset_m(plane.offset_m);
  out->set_inliers(static_cast<uint32_t>(std::max(0, plane.inliers)));
  out->set_rms_m(plane.rms_m);
}

std::optional<FloorPlane> FromWire(const wire::FloorPlane& plane) {
  FloorPlane out;
  out.normal = ToEigen(plane.normal());
  out.offset_m = plane.offset_m();
  out.inliers = static_cast<int>(std::min<uint32_t>(plane.inliers(), 1u << 30));
  out.rms_m = plane.rms_m();
  if (!out.normal.allFinite() || !std::isfinite(out.offset_m) ||
      std::abs(out.normal.norm() - 1) > 0.01 || std::abs(out.offset_m) > 100)
    return std::nullopt;
  out.normal.normalize();
  return out;
}

std::string DepthToWireBytes(std::span<const uint16_t> depth_mm) {
  std::string bytes(depth_mm.size() * 2, '\0');
  for (size_t i = 0; i < depth_mm.size(); ++i) {
    bytes[2 * i] = static_cast<char>(depth_mm[i] & 0xff);
    bytes[2 * i + 1] = static_cast<char>(depth_mm[i] >> 8);
  }
  return bytes;
}

std::vector<uint16_t> DepthFromWireBytes(const std::string& bytes) {
  std::vector<uint16_t> depth(bytes.size() / 2);
  for (size_t i = 0; i < depth.size(); ++i) {
    depth[i] = static_cast<uint16_t>(
        static_cast<uint8_t>(bytes[2 * i]) |
        (static_cast<uint16_t>(static_cast<uint8_t>(bytes[2 * i + 1])) << 8));
  }
  return depth;
}

void SetVec3(const Eigen::Vector3d& v, wire::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

void ToWire(const Rigid3& pose, wire::Pose3* out) {
  SetVec3(pose.translation, out->mutable_translation());
  out->set_qw(pose.rotation.w());
  out->set_qx(pose.rotation.x());
  out->set_qy(pose.rotation.y());
  out->set_qz(pose.rotation.z());
}

Rigid3 FromWire(const wire::Pose3& pose) {
  Eigen::Quaterniond q(pose.qw(), pose.qx(), pose.qy(), pose.qz());
  if (!(q.norm() > 1e-9)) q = Eigen::Quaterniond::Identity();
  return Rigid3(q, ToEigen(pose.translation()));
}

void ToWire(const PinholeCamera& camera, wire::Intrinsics* out) {
  out->set_fx(camera.fx);
  out->set_fy(camera.fy);
  out->set_cx(camera.cx);
  out->set_cy(camera.cy);
}

int64_t TrueTimeOfSimulatedStamp(const wire::SensorTruth& truth,
                                 int64_t t_client_ns) {
  return std::llround(
      static_cast<double>(t_client_ns - truth.clock_offset_ns()) /
      (1 + truth.clock_drift()));
}

PinholeCamera CameraFromWire(const wire::SensorDescription& sensor) {
  PinholeCamera c;
  if (sensor.has_depth_intrinsics() && sensor.depth_intrinsics().fx() > 0) {
    c.fx = sensor.depth_intrinsics().fx();
    c.fy = sensor.depth_intrinsics().fy();
    c.cx = sensor.depth_intrinsics().cx();
    c.cy = sensor.depth_intrinsics().cy();
  }
  if (sensor.depth_width() > 0)
    c.width = static_cast<int>(sensor.depth_width());
  if (sensor.depth_height() > 0)
    c.height = static_cast<int>(sensor.depth_height());
  return c;
}

}  // namespace trimo
