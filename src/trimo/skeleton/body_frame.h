#pragma once

#include <Eigen/Core>
#include <array>
#include <compare>
#include <cstdint>
#include <vector>

#include "trimo/skeleton/joints.h"
#include "trimo/util/status.h"

namespace trimo {

// Which sensor (and so which client) a measurement came from. Its own type
// because mixing it up with a body's tracking id is a bug.
struct SensorId {
  uint32_t value = 0;
  auto operator<=>(const SensorId&) const = default;
};

// One joint as a sensor reports it, in that sensor's camera space (metres,
// Kinect v2 convention: +z out of the lens, +y up, +x to the sensor's left).
struct JointObservation {
  Eigen::Vector3d position_in_sensor = Eigen::Vector3d::Zero();
  TrackingState state = TrackingState::kNotTracked;
};

// One tracked person in one sensor's frame. The tracking id is the sensor's
// own and means nothing to other sensors.
struct Body {
  uint64_t tracking_id = 0;
  JointArray<JointObservation> joints{};
};

// Everything one sensor's body tracker reported at one capture instant.
// The time stamp is the client's clock; the server maps it to its own.
struct BodyFrame {
  SensorId sensor_id;
  int64_t t_client_ns = 0;
  uint64_t sequence = 0;
  std::vector<Body> bodies;  // at most kMaxBodies
};

// No depth sensor sees a body this far away (Kinect v2 reaches 8 m, Azure
// Kinect 5.5 m): a joint beyond it is a wrong value, not a far person.
inline constexpr double kMaxJointRangeM = 100;

// OK if the frame holds at most kMaxBodies bodies with distinct tracking ids
// and every joint that is not NotTracked has a finite position within
// kMaxJointRangeM of the sensor; otherwise an error naming the body and
// joint.
Status ValidateBodyFrame(const BodyFrame& frame);

}  // namespace trimo
