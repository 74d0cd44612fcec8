#include "trimo/pipeline/fusion_pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "trimo/fusion/body_fusion.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

double JointSigma(const FusedJoint& joint) {
  return std::sqrt(joint.covariance.trace() / 3);
}

// Frames further apart than this are not interpolated between, nor is a
// velocity taken from them (a sensor that dropped frames).
constexpr double kMaxFrameGapS = 0.1;
// A sensor keeps at most this many frames (a long look-ahead at a high
// rate); more are dropped from the front.
constexpr size_t kMaxFramesPerSensor = 512;

const Body* FindBody(const BodyFrame& f, uint64_t tracking_id) {
  for (const Body& b : f.bodies)
    if (b.tracking_id == tracking_id) return &b;
  return nullptr;
}

// `a` brought to instant u of the way from a to b (u in [0, 1]: between
// them; u > 1: on from b at the speed from a to b, capped). A joint only
// one of them tracks keeps that one's position.
Body Blend(const Body& a, const Body& b, double u, double max_step_m) {
  Body out = u <= 0.5 ? a : b;
  for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
    const JointObservation& ja = a.joints[j];
    const JointObservation& jb = b.joints[j];
    if (ja.state == TrackingState::kNotTracked ||
        jb.state == TrackingState::kNotTracked)
      continue;
    Eigen::Vector3d step = u * (jb.position_in_sensor - ja.position_in_sensor);
    if (u > 1) {
      // Extrapolated: a glitch between the two frames must not throw the
      // joint further than a fast limb moves.
      Eigen::Vector3d on =
          step - (jb.position_in_sensor - ja.position_in_sensor);
      if (on.norm() > max_step_m) on *= max_step_m / on.norm();
      step = (jb.position_in_sensor - ja.position_in_sensor) + on;
    }
    out.joints[j].position_in_sensor = ja.position_in_sensor + step;
  }
  return out;
}

}  // namespace

StatusOr<FusionMethod> ParseFusionMethod(std::string_view name) {
  if (name == "trimo") return FusionMethod::kTrimo;
  if (name == "nls") return FusionMethod::kNls;
  if (name == "linear") return FusionMethod::kLinear;
  if (name == "geometric") return FusionMethod::kGeometric;
  return InvalidArgumentError(fmt::format(
      "unknown fusion method '{}' (trimo, nls, linear or geometric)", name));
}

std::string_view FusionMethodName(FusionMethod method) {
  switch (method) {
    case FusionMethod::kTrimo:
      return "trimo";
    case FusionMethod::kNls:
      return "nls";
    case FusionMethod::kLinear:
      return "linear";
    case FusionMethod::kGeometric:
      return "geometric";
  }
  return "trimo";
}

Status FusionPipelineOptions::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("rate_hz", rate_hz, OptionRange::Within(0, 1000)));
  TRIMO_RETURN_IF_ERROR(CheckOption("lag_s", lag_s, OptionRange::Within(0, 2)));
  TRIMO_RETURN_IF_ERROR(CheckOption("max_extrapolation_s", max_extrapolation_s,
                                    {0, 1, true, false}));
  TRIMO_RETURN_IF_ERROR(
      CheckOption("max_speed_mps", max_speed_mps, OptionRange::Positive()));
  return tracker.Check();
}

void ViewAligner::SetSensor(uint32_t sensor_id, const Rigid3& world_from_sensor,
                            const PinholeCamera& camera) {
  Sensor& s = sensors_[sensor_id];
  s.world_from_sensor = world_from_sensor;
  s.camera = camera;
}

std::map<uint32_t, Rigid3> ViewAligner::Poses() const {
  std::map<uint32_t, Rigid3> out;
  for (const auto& [id, s] : sensors_) out[id] = s.world_from_sensor;
  return out;
}

bool ViewAligner::Add(BodyFrame frame, int64_t t_ns) {
  auto it = sensors_.find(frame.sensor_id.value);
  if (it == sensors_.end() ||
      (!it->second.frames.empty() && t_ns <= it->second.frames.back().t_ns))
    return false;
  Sensor& sensor = it->second;
  sensor.frames.push_back({t_ns, std::move(frame)});
  if (sensor.frames.size() > kMaxFramesPerSensor) sensor.frames.pop_front();
  return true;
}

void ViewAligner::ForgetBefore(int64_t t_ns) {
  for (auto& [id, s] : sensors_) {
    while (s.frames.size() > 2 && s.frames[2].t_ns <= t_ns)
      s.frames.pop_front();
  }
}

FusionPipeline::FusionPipeline(FusionPipelineOptions options)
    : options_(options),
      tracker_(options_.tracker),
      aligner_({options_.align, options_.max_extrapolation_s,
                options_.max_speed_mps}) {}

bool FusionPipeline::Push(BodyFrame frame, int64_t t_ns,
                          std::vector<FusedInstant>* out) {
  const uint32_t id = frame.sensor_id.value;
  const int64_t reach_ns = SecondsToNanos(options_.max_extrapolation_s);
  if ((last_fused_ns_ != INT64_MIN && t_ns < last_fused_ns_ - reach_ns) ||
      !aligner_.Add(std::move(frame), t_ns)) {
    ++dropped_[id];
    return false;
  }
  if (!started_) {
    started_ = true;
    if (options_.rate_hz > 0) {
      // The first tick on the grid at or after the first frame.
      const double k =
          std::ceil(static_cast<double>(t_ns) * 1e-9 * options_.rate_hz);
      next_instant_ns_ = std::llround(k * 1e9 / options_.rate_hz);
    }
  }
  newest_ns_ = std::max(newest_ns_, t_ns);
  if (options_.rate_hz <= 0 && t_ns > last_fused_ns_) {
    pending_.insert(std::upper_bound(pending_.begin(), pending_.end(), t_ns),
                    t_ns);
  }
  EmitDue(newest_ns_ - SecondsToNanos(options_.lag_s), out);
  return true;
}

void FusionPipeline::Flush(std::vector<FusedInstant>* out) {
  EmitDue(newest_ns_, out);
}

void FusionPipeline::EmitDue(int64_t up_to_ns, std::vector<FusedInstant>* out) {
  if (!started_) return;
  if (options_.rate_hz > 0) {
    const double period_ns = 1e9 / options_.rate_hz;
    // A jump of the newest capture time (a sensor's clock re-estimated,
    // frames after a long pause): the ticks no view can reach are skipped.
    const int64_t reach_ns = SecondsToNanos(options_.max_extrapolation_s);
    if (up_to_ns - next_instant_ns_ > reach_ns + SecondsToNanos(1.0)) {
      const double k =
          std::ceil(static_cast<double>(up_to_ns - reach_ns) / period_ns);
      next_instant_ns_ = std::llround(k * period_ns);
    }
    while (next_instant_ns_ <= up_to_ns) {
      FuseAt(next_instant_ns_, out);
      const double k =
          std::round(static_cast<double>(next_instant_ns_) / period_ns) + 1;
      next_instant_ns_ = std::llround(k * period_ns);
    }
  } else {
    while (!pending_.empty() && pending_.front() <= up_to_ns) {
      const int64_t t = pending_.front();
      pending_.pop_front();
      FuseAt(t, out);
    }
  }
  aligner_.ForgetBefore(last_fused_ns_);
}

std::vector<BodyView> ViewAligner::ViewsAt(int64_t t_ns,
                                           std::deque<Body>* storage,
                                           int64_t* newest_used_ns) const {
  std::vector<BodyView> views;
  const int64_t reach_ns = SecondsToNanos(options_.max_extrapolation_s);
  const int64_t gap_ns = SecondsToNanos(kMaxFrameGapS);
  const double t_s = NanosToSeconds(t_ns);
  for (const auto& entry : sensors_) {
    // Named, not bound: the lambda below captures them.
    const uint32_t sid = entry.first;
    const Sensor& s = entry.second;
    const auto after = std::upper_bound(
        s.frames.begin(), s.frames.end(), t_ns,
        [](int64_t t, const Stamped& f) { return t < f.t_ns; });
    const Stamped* before =
        after == s.frames.begin() ? nullptr : &*std::prev(after);
    const Stamped* next = after == s.frames.end() ? nullptr : &*after;
    const Stamped* earlier = before && std::prev(after) != s.frames.begin()
                                 ? &*std::prev(after, 2)
                                 : nullptr;
    if (before && t_ns - before->t_ns > reach_ns) before = nullptr;
    if (next && next->t_ns - t_ns > reach_ns) next = nullptr;
    if (!options_.align) next = nullptr;
    if (newest_used_ns) {
      for (const Stamped* f : {before, next})
        if (f) *newest_used_ns = std::max(*newest_used_ns, f->t_ns);
    }
    auto add = [&](const Body& b, double view_t_s) {
      views.push_back({sid, s.world_from_sensor, s.camera, &b, view_t_s});
    };
    if (!options_.align) {
      // As captured: the newest frame at or before the instant.
      if (before)
        for (const Body& b : before->frame.bodies)
          add(b, NanosToSeconds(before->t_ns));
      continue;
    }
    if (before && next && next->t_ns - before->t_ns <= gap_ns) {
      const double u = static_cast<double>(t_ns - before->t_ns) /
                       static_cast<double>(next->t_ns - before->t_ns);
      for (const Body& b : before->frame.bodies) {
        const Body* later = FindBody(next->frame, b.tracking_id);
        if (later) {
          storage->push_back(Blend(b, *later, u, 0));
          add(storage->back(), t_s);
        } else if (u <= 0.5) {
          add(b, NanosToSeconds(before->t_ns));
        }
      }
      for (const Body& b : next->frame.bodies) {
        if (!FindBody(before->frame, b.tracking_id) && u > 0.5)
          add(b, NanosToSeconds(next->t_ns));
      }
    } else if (before) {
      const bool has_velocity =
          earlier && before->t_ns - earlier->t_ns <= gap_ns;
      for (const Body& b : before->frame.bodies) {
        const Body* prior =
            has_velocity ? FindBody(earlier->frame, b.tracking_id) : nullptr;
        if (!prior) {
          add(b, NanosToSeconds(before->t_ns));
          continue;
        }
        const double u = static_cast<double>(t_ns - earlier->t_ns) /
                         static_cast<double>(before->t_ns - earlier->t_ns);
        storage->push_back(Blend(
            *prior, b, u,
            options_.max_speed_mps * NanosToSeconds(t_ns - before->t_ns)));
        add(storage->back(), t_s);
      }
    } else if (next) {
      for (const Body& b : next->frame.bodies)
        add(b, NanosToSeconds(next->t_ns));
    }
  }
  return views;
}

void FusionPipeline::FuseAt(int64_t t_ns, std::vector<FusedInstant>* out) {
  if (t_ns <= last_fused_ns_) return;
  last_fused_ns_ = t_ns;
  std::deque<Body> storage;
  FusedInstant instant;
  instant.t_ns = t_ns;
  const std::vector<BodyView> views =
      aligner_.ViewsAt(t_ns, &storage, &instant.newest_capture_ns);
  if (views.empty()) return;
  instant.people = tracker_.Update(NanosToSeconds(t_ns), views);
  for (FusedPerson& p : instant.people) {
    for (size_t i : p.views) p.view_sensors.push_back(views[i].sensor_id);
    std::sort(p.view_sensors.begin(), p.view_sensors.end());
  }
  if (options_.method != FusionMethod::kTrimo) {
    ThesisOptions thesis;
    thesis.method = options_.method == FusionMethod::kNls ? ThesisMethod::kNls
                    : options_.method == FusionMethod::kLinear
                        ? ThesisMethod::kLinear
                        : ThesisMethod::kGeometric;
    for (FusedPerson& p : instant.people) {
      std::vector<BodyView> mine;
      mine.reserve(p.views.size());
      for (size_t i : p.views) mine.push_back(views[i]);
      const auto joints = FuseBodyThesis(mine, thesis);
      for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
        FusedJoint& fj = p.body.joints[j];
        fj.valid = joints[j].has_value();
        if (joints[j]) fj.position = *joints[j];
        fj.covariance.setZero();
      }
    }
  }
  ++fused_instants_;
  out->push_back(std::move(instant));
}

std::vector<ViewAligner::RawBody> ViewAligner::RawBodies() const {
  std::vector<RawBody> out;
  for (const auto& [id, s] : sensors_) {
    if (s.frames.empty()) continue;
    for (const Body& b : s.frames.back().frame.bodies) {
      RawBody raw{id, {}};
      for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
        const JointObservation& o = b.joints[j];
        if (o.state == TrackingState::kNotTracked) continue;
        raw.joints[j] = s.world_from_sensor * o.position_in_sensor;
      }
      out.push_back(raw);
    }
  }
  return out;
}

void ToWire(const FusedPerson& p, FusionMethod method,
            wire::FusedPersonMsg* m) {
  m->set_person_id(p.id);
  m->set_sensors(static_cast<uint32_t>(p.sensors));
  m->set_side_confidence(p.side_confidence);
  m->set_side_switches(static_cast<uint32_t>(p.side_switches));
  for (uint32_t id : p.view_sensors) m->add_view_sensor_ids(id);
  for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
    const FusedJoint& fj = p.body.joints[j];
    wire::FusedJointMsg* jm = m->add_joints();
    jm->set_valid(fj.valid);
    jm->set_views(static_cast<uint32_t>(fj.views_used));
    if (!fj.valid) continue;
    SetVec3(fj.position, jm->mutable_position());
    // The thesis's methods give no uncertainty.
    if (method == FusionMethod::kTrimo) jm->set_sigma_m(JointSigma(fj));
  }
}

void ToWire(const FusedInstant& instant, FusionMethod method,
            wire::FusedFrame* out) {
  // Cleared, not destroyed: the people and joints of the last frame are
  // filled in again instead of allocated.
  out->Clear();
  out->set_t_server_ns(instant.t_ns);
  out->set_method(std::string(FusionMethodName(method)));
  for (const FusedPerson& p : instant.people)
    ToWire(p, method, out->add_people());
}

SkeletonSample SkeletonSampleOf(const FusedBody& body) {
  SkeletonSample out{};
  for (int j = 0; j < kJointCount; ++j) {
    const FusedJoint& fj = body.joints[j];
    if (!fj.valid) continue;
    out[j].valid = true;
    out[j].position = fj.position;
    out[j].sigma_m = JointSigma(fj);
  }
  return out;
}

}  // namespace trimo
