#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/util/status.h"

namespace trimo {

// Fused skeletons to other programs over OSC (UDP, Debian's liblo), one
// bundle per fused frame, at most `rate_hz` a second:
//   /trimo/frame             i:frame number  f:time (s)  i:people
//   /trimo/person/ID/JOINT   f:x f:y f:z (m, world)  f:sigma (m)  i:views
//   /trimo/person/ID/angle/COORDINATE   f:degrees (pelvis_t*: metres)
// JOINT is the Kinect joint name (SpineBase ... ThumbRight); joints that
// are not valid are not sent. COORDINATE is OpenSim's name (knee_angle_r;
// kinematics/body_model.h), once the person's body is scaled.
// docs/protocol.md describes it.
class OscStream {
 public:
  // `target` is HOST:PORT.
  static StatusOr<std::unique_ptr<OscStream>> Create(const std::string& target,
                                                     double rate_hz = 30);
  ~OscStream();
  void Send(const wire::FusedFrame& frame, double t_session_s);
  uint64_t bundles_sent() const { return sent_; }

 private:
  OscStream() = default;
  void* address_ = nullptr;  // lo_address
  double period_s_ = 0;
  double last_s_ = -1e9;
  uint64_t sent_ = 0;
};

}  // namespace trimo
