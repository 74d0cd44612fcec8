#include "trimo/server/live_fusion.h"

#include <cmath>

#include "trimo/protocol/convert.h"
#include "trimo/util/time.h"

namespace trimo {

LiveFusion::LiveFusion(Options options)
    : options_(options), tracker_(options_.tracker) {}

void LiveFusion::SetSensor(uint32_t sensor_id, const Rigid3& world_from_sensor,
                           const PinholeCamera& camera) {
  Sensor& s = sensors_[sensor_id];
  s.world_from_sensor = world_from_sensor;
  s.camera = camera;
}

void LiveFusion::RemoveSensor(uint32_t sensor_id) { sensors_.erase(sensor_id); }

const std::map<uint32_t, Rigid3> LiveFusion::Poses() const {
  std::map<uint32_t, Rigid3> out;
  for (const auto& [id, s] : sensors_) out[id] = s.world_from_sensor;
  return out;
}

bool LiveFusion::Add(BodyFrame frame, int64_t t_capture_server_ns) {
  const uint32_t id = frame.sensor_id.value;
  auto it = sensors_.find(id);
  if (it == sensors_.end()) return false;
  Sensor& sensor = it->second;
  const int64_t window_ns = SecondsToNanos(options_.window_s);
  if ((sensor.latest && t_capture_server_ns <= sensor.latest_t_ns) ||
      t_capture_server_ns < newest_t_ns_ - window_ns) {
    ++dropped_[id];
    return false;
  }
  sensor.latest = std::move(frame);
  sensor.latest_t_ns = t_capture_server_ns;
  newest_t_ns_ = std::max(newest_t_ns_, t_capture_server_ns);
  return true;
}

void LiveFusion::Fuse(int64_t t_capture_server_ns, wire::FusedFrame* out) {
  const int64_t window_ns = SecondsToNanos(options_.window_s);
  std::vector<BodyView> views;
  for (const auto& [sid, s] : sensors_) {
    if (!s.latest || std::abs(s.latest_t_ns - t_capture_server_ns) > window_ns)
      continue;
    for (const Body& b : s.latest->bodies) {
      views.push_back({sid, s.world_from_sensor, s.camera, &b,
                       NanosToSeconds(s.latest_t_ns)});
    }
  }
  // Cleared, not destroyed: the people and joints of the last frame are
  // filled in again instead of allocated.
  out->Clear();
  out->set_t_server_ns(t_capture_server_ns);
  out->set_method("trimo");
  const std::vector<FusedPerson> people =
      tracker_.Update(NanosToSeconds(t_capture_server_ns), views);
  for (const FusedPerson& p : people) ToWire(p, out->add_people());
  ++fused_frames_;
}

std::optional<wire::FusedFrame> LiveFusion::Push(BodyFrame frame,
                                                 int64_t t_capture_server_ns) {
  if (!Add(std::move(frame), t_capture_server_ns)) return std::nullopt;
  wire::FusedFrame out;
  Fuse(t_capture_server_ns, &out);
  return out;
}

std::vector<LiveFusion::RawBody> LiveFusion::RawBodies() const {
  std::vector<RawBody> out;
  for (const auto& [id, s] : sensors_) {
    if (!s.latest) continue;
    for (const Body& b : s.latest->bodies) {
      RawBody raw{id, {}};
      for (int j = 0; j < kJointCount; ++j) {
        const JointObservation& o = b.joints[static_cast<size_t>(j)];
        if (o.state == TrackingState::kNotTracked) continue;
        raw.joints[static_cast<size_t>(j)] =
            s.world_from_sensor * o.position_in_sensor;
      }
      out.push_back(raw);
    }
  }
  return out;
}

void ToWire(const FusedPerson& p, wire::FusedPersonMsg* m) {
  m->set_person_id(p.id);
  m->set_sensors(static_cast<uint32_t>(p.sensors));
  m->set_side_confidence(p.side_confidence);
  m->set_side_switches(static_cast<uint32_t>(p.side_switches));
  for (int j = 0; j < kJointCount; ++j) {
    const FusedJoint& fj = p.body.joints[static_cast<size_t>(j)];
    wire::FusedJointMsg* jm = m->add_joints();
    jm->set_valid(fj.valid);
    jm->set_views(static_cast<uint32_t>(fj.views_used));
    if (fj.valid) {
      SetVec3(fj.position, jm->mutable_position());
      jm->set_sigma_m(std::sqrt(fj.covariance.trace() / 3));
    }
  }
}

}  // namespace trimo
