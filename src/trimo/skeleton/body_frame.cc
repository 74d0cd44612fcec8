#include "trimo/skeleton/body_frame.h"

#include <fmt/format.h>

#include <set>

namespace trimo {

Status ValidateBodyFrame(const BodyFrame& frame) {
  if (frame.bodies.size() > static_cast<size_t>(kMaxBodies)) {
    return InvalidArgumentError(fmt::format(
        "body frame {} of sensor {} has {} bodies, at most {} allowed",
        frame.sequence, frame.sensor_id.value, frame.bodies.size(),
        kMaxBodies));
  }
  std::set<uint64_t> ids;
  for (size_t b = 0; b < frame.bodies.size(); ++b) {
    const Body& body = frame.bodies[b];
    if (!ids.insert(body.tracking_id).second) {
      return InvalidArgumentError(
          fmt::format("body frame {} of sensor {} has tracking id {} twice",
                      frame.sequence, frame.sensor_id.value, body.tracking_id));
    }
    for (int j = 0; j < kJointCount; ++j) {
      const JointObservation& joint = body.joints[j];
      if (joint.state != TrackingState::kNotTracked &&
          !joint.position_in_sensor.allFinite()) {
        return InvalidArgumentError(fmt::format(
            "body frame {} of sensor {}: body {} joint {} is {} but its "
            "position is not finite",
            frame.sequence, frame.sensor_id.value, b, JointName(JointAt(j)),
            TrackingStateName(joint.state)));
      }
      // stableNorm: 1e308 m is said as such, not as inf.
      if (joint.state != TrackingState::kNotTracked &&
          joint.position_in_sensor.stableNorm() > kMaxJointRangeM) {
        return InvalidArgumentError(fmt::format(
            "body frame {} of sensor {}: body {} joint {} is {:.3g} m from "
            "the sensor (at most {:.0f} m)",
            frame.sequence, frame.sensor_id.value, b, JointName(JointAt(j)),
            joint.position_in_sensor.stableNorm(), kMaxJointRangeM));
      }
    }
  }
  return Status::Ok();
}

}  // namespace trimo
