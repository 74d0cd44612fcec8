#include "trimo/viz/osc_stream.h"

#include <fmt/format.h>
#include <lo/lo.h>

#include "trimo/kinematics/body_model.h"
#include "trimo/skeleton/joints.h"

namespace trimo {

StatusOr<std::unique_ptr<OscStream>> OscStream::Create(
    const std::string& target, double rate_hz) {
  const auto colon = target.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == target.size())
    return InvalidArgumentError("OSC target must be HOST:PORT, got '" + target +
                                "'");
  if (!(rate_hz > 0)) return InvalidArgumentError("OSC rate must be > 0");
  const std::string host = target.substr(0, colon);
  const std::string port = target.substr(colon + 1);
  lo_address a = lo_address_new(host.c_str(), port.c_str());
  if (!a)
    return InvalidArgumentError(
        fmt::format("cannot make an OSC address of '{}'", target));
  auto s = std::unique_ptr<OscStream>(new OscStream());
  s->address_ = a;
  s->period_s_ = 1.0 / rate_hz;
  return s;
}

OscStream::~OscStream() {
  if (address_) lo_address_free(static_cast<lo_address>(address_));
}

void OscStream::Send(const wire::FusedFrame& frame, double t_session_s) {
  if (t_session_s - last_s_ < period_s_ * 0.999) return;
  last_s_ = t_session_s;
  lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
  std::vector<lo_message> messages;
  std::vector<std::string> paths;
  // The bundle keeps pointers to the paths: no reallocation.
  paths.reserve(1 + static_cast<size_t>(frame.people_size()) *
                        (kJointCount + kCoordinateCount));
  lo_message head = lo_message_new();
  lo_message_add_int32(head, static_cast<int32_t>(sent_));
  lo_message_add_float(head, static_cast<float>(t_session_s));
  lo_message_add_int32(head, frame.people_size());
  paths.push_back("/trimo/frame");
  lo_bundle_add_message(bundle, paths.back().c_str(), head);
  messages.push_back(head);
  for (const wire::FusedPersonMsg& p : frame.people()) {
    for (int j = 0; j < std::min(kJointCount, p.joints_size()); ++j) {
      const wire::FusedJointMsg& jm = p.joints(j);
      if (!jm.valid()) continue;
      lo_message m = lo_message_new();
      lo_message_add_float(m, static_cast<float>(jm.position().x()));
      lo_message_add_float(m, static_cast<float>(jm.position().y()));
      lo_message_add_float(m, static_cast<float>(jm.position().z()));
      lo_message_add_float(m, static_cast<float>(jm.sigma_m()));
      lo_message_add_int32(m, static_cast<int32_t>(jm.views()));
      paths.push_back(fmt::format("/trimo/person/{}/{}", p.person_id(),
                                  JointName(JointAt(j))));
      lo_bundle_add_message(bundle, paths.back().c_str(), m);
      messages.push_back(m);
    }
    if (p.coordinates_size() == kCoordinateCount) {
      for (int c = 0; c < kCoordinateCount; ++c) {
        lo_message m = lo_message_new();
        lo_message_add_float(m, static_cast<float>(p.coordinates(c)));
        paths.push_back(fmt::format("/trimo/person/{}/angle/{}", p.person_id(),
                                    CoordinateName(CoordinateAt(c))));
        lo_bundle_add_message(bundle, paths.back().c_str(), m);
        messages.push_back(m);
      }
    }
  }
  // A receiver that is not there is not an error: UDP, fire and forget.
  lo_send_bundle(static_cast<lo_address>(address_), bundle);
  lo_bundle_free(bundle);
  for (lo_message m : messages) lo_message_free(m);
  ++sent_;
}

}  // namespace trimo
