#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "trimo/calib/floor_plane.h"
#include "trimo/calib/wand_detect.h"
#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/protocol/trimo.pb.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// Between the in-memory model and wire messages. The From* direction
// validates: the bytes came from outside.

void ToWire(const BodyFrame& frame, wire::BodyFrame* out);
// Fails, naming the body and joint, on a body with other than 25 joints, an
// unknown tracking state, a non-finite position of a reported joint, or more
// than kMaxBodies bodies.
StatusOr<BodyFrame> FromWire(const wire::BodyFrame& frame);

void SetVec3(const Eigen::Vector3d& v, wire::Vec3* out);
inline Eigen::Vector3d ToEigen(const wire::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
void ToWire(const Rigid3& pose, wire::Pose3* out);
// A non-unit quaternion is normalized; a zero one gives the identity.
Rigid3 FromWire(const wire::Pose3& pose);
void ToWire(const PinholeCamera& camera, wire::Intrinsics* out);
// The camera of a sensor description (its depth intrinsics and size).
PinholeCamera CameraFromWire(const wire::SensorDescription& sensor);
// The true session time of a simulated client's stamp: the simulator's
// client clock (t_client = offset + (1 + drift) t, sim/sensor_sim.h's
// ClientClock) turned back.
int64_t TrueTimeOfSimulatedStamp(const wire::SensorTruth& truth,
                                 int64_t t_client_ns);

// What a wand detection found (found; if so the tip, quality and pixels);
// the sensor, time stamp and sequence are the caller's.
void ToWire(const WandDetection& detection, wire::WandObservation* out);

// A floor plane on the wire and back: nothing when it is not finite or its
// normal is not a direction (a hostile or broken client's).
void ToWire(const FloorPlane& plane, wire::FloorPlane* out);
std::optional<FloorPlane> FromWire(const wire::FloorPlane& plane);

// Checks a depth frame's size against its declared width and height.
Status ValidateDepthFrame(const wire::DepthFrame& frame);
// A depth image's millimetres as the wire carries them (little-endian
// uint16), and back (`bytes` holds an even number of them).
std::string DepthToWireBytes(std::span<const uint16_t> depth_mm);
std::vector<uint16_t> DepthFromWireBytes(const std::string& bytes);

}  // namespace trimo
