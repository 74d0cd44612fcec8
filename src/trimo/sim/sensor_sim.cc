#include "trimo/sim/sensor_sim.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "trimo/sim/tracker_fit.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

using J = JointType;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Which hand or foot an extremity joint belongs to (0-3), or -1.
int EndGroup(JointType j) {
  switch (j) {
    case J::kWristLeft:
    case J::kHandLeft:
    case J::kHandTipLeft:
    case J::kThumbLeft:
      return 0;
    case J::kWristRight:
    case J::kHandRight:
    case J::kHandTipRight:
    case J::kThumbRight:
      return 1;
    case J::kAnkleLeft:
    case J::kFootLeft:
      return 2;
    case J::kAnkleRight:
    case J::kFootRight:
      return 3;
    default:
      return -1;
  }
}

// Every joint after its parent.
const std::array<JointType, kJointCount>& JointsParentsFirst() {
  static const std::array<JointType, kJointCount> order = [] {
    std::array<JointType, kJointCount> o = AllJoints();
    auto depth = [](JointType j) {
      int d = 0;
      for (auto p = ParentJoint(j); p; p = ParentJoint(*p)) ++d;
      return d;
    };
    std::stable_sort(o.begin(), o.end(), [&](JointType a, JointType b) {
      return depth(a) < depth(b);
    });
    return o;
  }();
  return order;
}

// Kinect v2 tracking ids are large 64-bit numbers; keep that flavour so
// nothing downstream assumes small ones.
constexpr uint64_t kTrackingIdBase = 72057594037927936ull;

}  // namespace

SimulationParams SimulationParamsFor(SensorModel model) {
  SimulationParams p;
  if (model != SensorModel::kAzureKinect) return p;
  SkeletonErrorParams& k = p.skeleton;
  // Real Azure Kinect (SDK 1.0, two synchronised devices 46 degrees apart,
  // 2-2.5 m): robust jitter 1.2-1.9 / 1.3-1.7 / 1.7-2.4 mm (trunk, limb,
  // extremity), its standard deviation 1.5-6.4 mm, jumps over 5 cm at most
  // 0.2 %, bone-length std 4.3-12.9 mm, two views 17.5-28 mm apart
  // (median) after their best rigid fit.
  k.jitter_sigma_m = {0.0013, 0.0013, 0.0016};
  k.jitter_tail_probability = {0.03, 0.03, 0.03};
  k.jitter_tail_scale = 5.0;
  k.end_jitter_shared_share = 0.5;
  k.glitch_rate_hz = {0.0, 0.001, 0.005};
  k.joint_drift_sigma_m = {0.004, 0.005, 0.006};
  k.view_bone_angle_sigma_deg = 1.5;
  k.bone_wobble_sigma_deg = {1.5, 1.5, 1.5};
  k.body_drift_sigma_m = 0.007;
  return p;
}

Status SimulationParams::Check() const {
  // Each part's message says which part: "timing: option ...".
  const std::pair<const char*, Status> parts[] = {
      {"skeleton", skeleton.Check()},
      {"timing", timing.Check()},
      {"clock", clock.Check()},
      {"network", network.Check()},
      {"depth", depth.Check()}};
  for (const auto& [part, status] : parts) {
    if (!status.ok())
      return InvalidArgumentError(
          fmt::format("{}: {}", part, status.message()));
  }
  return Status::Ok();
}

SensorSimulator::SensorSimulator(const VirtualSensor& sensor,
                                 const SimulationParams& params,
                                 uint64_t session_seed)
    : sensor_(sensor),
      sensor_from_world_(sensor.world_from_sensor.Inverse()),
      params_(params),
      rng_(SplitMix64(session_seed ^ SplitMix64(0x51ed270b27ULL + sensor.id))),
      next_tracking_id_(kTrackingIdBase + 1000ull * sensor.id) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  clock_.offset_ns = SecondsToNanos(params_.clock.max_offset_s * unit(rng_));
  clock_.drift = params_.clock.drift_sigma_ppm * 1e-6 * normal(rng_);
  std::uniform_real_distribution<double> phase(
      0.0, 1.0 / params_.timing.frame_rate_hz);
  // Drawn even when triggered, so that the rest of the session's random
  // draws stay the same.
  const double drawn_phase_s = phase(rng_);
  phase_ns_ = params_.timing.triggered ? 0 : SecondsToNanos(drawn_phase_s);
}

Eigen::Vector3d SensorSimulator::RandomUnit() {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng_), n(rng_), n(rng_));
  const double norm = v.norm();
  return norm > 1e-12 ? Eigen::Vector3d(v / norm) : Eigen::Vector3d::UnitX();
}

SensorSimulator::PersonState& SensorSimulator::StateFor(size_t person) {
  auto it = people_.find(person);
  if (it != people_.end()) return it->second;
  PersonState s;
  s.failure_rng.seed(SplitMix64(rng_()));
  std::normal_distribution<double> n(0.0, params_.skeleton.view_bias_sigma_m);
  s.view_offset = Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
  std::normal_distribution<double> turn(
      0.0, params_.skeleton.view_bone_angle_sigma_deg * M_PI / 180);
  for (auto& b : s.bone_bias) {
    const Eigen::Vector3d v(turn(rng_), turn(rng_), turn(rng_));
    const double angle = v.norm();
    b = angle > 0 ? Eigen::AngleAxisd(angle, v / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  }
  return people_.emplace(person, s).first->second;
}

void SensorSimulator::StartErrors(PersonState& state, double t_s) {
  const SkeletonErrorParams& e = params_.skeleton;
  const double period = 1.0 / params_.timing.frame_rate_hz;
  state.body_drift.Start(e.body_drift_sigma_m, e.body_drift_time_constant_s,
                         period, rng_);
  for (int j = 0; j < kJointCount; ++j) {
    JointState& js = state.joints[j];
    js.drift.Start(
        e.joint_drift_sigma_m[static_cast<size_t>(ClassOf(JointAt(j)))],
        e.joint_drift_time_constant_s, period, rng_);
    const auto joint_class = static_cast<size_t>(ClassOf(JointAt(j)));
    js.wobble.Start(e.bone_wobble_sigma_deg[joint_class] * M_PI / 180,
                    e.bone_wobble_correlation_s[joint_class], period, rng_);
    js.glitch_frames_left = 0;
  }
  state.failure = Failure();
  state.drifting = true;
  state.drift_t_s = t_s;
}

void SensorSimulator::AdvanceErrors(PersonState& state, double t_s,
                                    const JointPositions& pose) {
  const SkeletonErrorParams& e = params_.skeleton;
  const double rate = params_.timing.frame_rate_hz;
  const double steps_wanted = std::round((t_s - state.drift_t_s) * rate);
  // After a long absence (or going back in time) the past is forgotten:
  // the processes start again from their stationary distribution.
  const double forget_after =
      5 * rate *
      std::max(e.body_drift_time_constant_s, e.joint_drift_time_constant_s);
  if (!state.drifting || steps_wanted < 0 || steps_wanted > forget_after) {
    StartErrors(state, t_s);
    return;
  }
  const int steps = static_cast<int>(steps_wanted);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_real_distribution<double> size(e.glitch_min_m, e.glitch_max_m);
  // Geometric duration in frames with the configured mean (at least 1).
  const double mean_frames = std::max(1.0, e.glitch_mean_duration_s * rate);
  std::geometric_distribution<int> extra_frames(1.0 / mean_frames);
  const HardPose hard = HardestPart(pose, sensor_.position());
  for (int k = 0; k < steps; ++k) {
    state.body_drift.Step(rng_);
    const double step_t = state.drift_t_s + (k + 1) / rate;
    if (state.failure.part < 0 || step_t > state.failure.end_s) {
      state.failure.part = -1;
      MaybeFail(state, step_t, pose, hard);
    }
    for (int j = 0; j < kJointCount; ++j) {
      JointState& js = state.joints[j];
      js.drift.Step(rng_);
      js.wobble.Step(rng_);
      if (js.glitch_frames_left > 0) {
        --js.glitch_frames_left;
        continue;
      }
      const double start_probability =
          e.glitch_rate_hz[static_cast<size_t>(ClassOf(JointAt(j)))] / rate;
      const auto parent = ParentJoint(JointAt(j));
      if (start_probability > 0 && parent && u01(rng_) < start_probability) {
        // The angle about the parent that moves the joint by the drawn
        // size (a half turn if the bone is too short for it), about an
        // axis across the bone: bone lengths stay as they are.
        const Eigen::Vector3d bone = pose[j] - pose[Index(*parent)];
        const double length = bone.norm();
        const double moved = size(rng_);
        const double angle =
            moved >= 2 * length ? M_PI : 2 * std::asin(moved / (2 * length));
        Eigen::Vector3d axis = RandomUnit();
        if (length > 1e-9) {
          const Eigen::Vector3d along = bone / length;
          axis -= axis.dot(along) * along;
          axis = axis.norm() > 1e-9 ? Eigen::Vector3d(axis.normalized())
                                    : Eigen::Vector3d(along.unitOrthogonal());
        }
        js.glitch_rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
        js.glitch_frames_left = 1 + extra_frames(rng_);
      }
    }
  }
  state.drift_t_s += steps / rate;
}

Eigen::Matrix3d SensorSimulator::Failure::At(double t_s) const {
  if (part < 0 || t_s <= start_s || t_s >= end_s)
    return Eigen::Matrix3d::Identity();
  // In and out over 0.2 s (or a third of a short episode), smoothly: a
  // failing fit slides off and snaps back within a few frames.
  const double ramp = std::min(0.2, (end_s - start_s) / 3);
  const double u =
      std::min({1.0, (t_s - start_s) / ramp, (end_s - t_s) / ramp});
  const double w = u * u * (3 - 2 * u);
  return Eigen::AngleAxisd(w * angle_rad, axis).toRotationMatrix();
}

void SensorSimulator::MaybeFail(PersonState& state, double t_s,
                                const JointPositions& pose,
                                const HardPose& hard) {
  const SkeletonErrorParams& e = params_.skeleton;
  const double rate_hz =
      e.failure_rate_hz + e.failure_hard_rate_hz * hard.difficulty;
  const double probability = rate_hz / params_.timing.frame_rate_hz;
  // Eight uniform numbers every frame, used or not.
  std::array<double, 8> u;
  for (double& x : u) {
    x = static_cast<double>(state.failure_rng() >> 11) * 0x1.0p-53;
  }
  if (probability <= 0 || u[0] >= probability) return;
  // The hard pose's part, or any limb or the upper trunk in an easy pose.
  static constexpr JointType kParts[] = {
      J::kElbowLeft, J::kElbowRight, J::kWristLeft,    J::kWristRight,
      J::kKneeLeft,  J::kKneeRight,  J::kSpineShoulder};
  const double hard_share = e.failure_hard_rate_hz * hard.difficulty / rate_hz;
  JointType part = hard.part;
  if (u[1] >= hard_share) {
    part = kParts[std::min(std::size(kParts) - 1,
                           static_cast<size_t>(u[2] * std::size(kParts)))];
  }
  const size_t at = static_cast<size_t>(Index(part));
  const size_t parent = static_cast<size_t>(Index(*ParentJoint(part)));
  // Turned so that the part's first joint lies the drawn distance off (a
  // half turn where its bone is too short), about an axis across the bone.
  const Eigen::Vector3d bone = pose[at] - pose[parent];
  const double length = bone.norm();
  const double moved =
      e.failure_min_m + u[3] * (e.failure_max_m - e.failure_min_m);
  Failure f;
  f.part = static_cast<int>(at);
  f.angle_rad =
      moved >= 2 * length ? M_PI : 2 * std::asin(moved / (2 * length));
  // A uniform direction on the sphere.
  const double z = 2 * u[4] - 1, phi = 2 * M_PI * u[5];
  const double rho = std::sqrt(std::max(0.0, 1 - z * z));
  Eigen::Vector3d axis(rho * std::cos(phi), rho * std::sin(phi), z);
  if (length > 1e-9) {
    const Eigen::Vector3d along = bone / length;
    axis -= axis.dot(along) * along;
  }
  f.axis = axis.norm() > 1e-9 ? Eigen::Vector3d(axis.normalized())
                              : Eigen::Vector3d(bone.unitOrthogonal());
  f.start_s = t_s;
  f.end_s = t_s + e.failure_min_s + u[6] * (e.failure_max_s - e.failure_min_s);
  state.failure = f;
}

bool SensorSimulator::SeesBack(const JointPositions& pose) const {
  Eigen::Vector3d to_sensor =
      sensor_.position() - pose[Index(JointType::kSpineBase)];
  to_sensor.y() = 0;
  if (to_sensor.norm() < 1e-9) return false;
  const double c = FacingDirection(pose).dot(to_sensor.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) >
         params_.skeleton.behind_angle_rad;
}

BodyFrame SensorSimulator::Measure(const Scene& scene, double t_s) {
  const SkeletonErrorParams& e = params_.skeleton;
  BodyFrame frame;
  frame.sensor_id = SensorId{sensor_.id};
  const Scene::Snapshot snap = scene.At(t_s);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);

  // People that left the scene lose their tracking id.
  for (auto& [person, state] : people_) {
    bool present = false;
    for (size_t p : snap.people) present = present || p == person;
    if (!present) state.tracking_id = 0;
  }
  for (size_t k = 0; k < snap.people.size(); ++k) {
    const JointPositions& pose = snap.poses[k];
    PersonState& state = StateFor(snap.people[k]);
    JointArray<bool> in_view{};
    int visible = 0;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d p = sensor_from_world_ * pose[j];
      const double range = p.norm();
      const auto px = sensor_.camera.Project(p);
      in_view[j] = px && sensor_.camera.InImage(*px) &&
                   range >= sensor_.min_range_m && range <= sensor_.max_range_m;
      visible += in_view[j] ? 1 : 0;
    }
    if (visible < e.min_joints_in_view ||
        frame.bodies.size() >= static_cast<size_t>(kMaxBodies)) {
      state.tracking_id = 0;
      continue;
    }
    if (state.tracking_id == 0) state.tracking_id = next_tracking_id_++;
    AdvanceErrors(state, t_s, pose);
    // The skeleton as this viewpoint fits it: shifted; the trunk turned
    // toward the sensor and untwisted, the arms turned toward it only, the
    // upper arm aimed from the untwisted shoulder at the elbow; every bone
    // turned by its fixed bias and its wobble and, while a glitch or a
    // failure lasts, turned again with everything that hangs off it;
    // parents first, so bone lengths stay.
    JointPositions fitted = pose;
    {
      const TrackerTurn tracker = TrackerTrunkTurn(pose, sensor_.position(), e);
      const Eigen::Matrix3d arms_turn =
          Eigen::AngleAxisd(tracker.arms_rad, Eigen::Vector3d::UnitY())
              .toRotationMatrix();
      const Eigen::Vector3d& base = pose[Index(JointType::kSpineBase)];
      const Eigen::Matrix3d failure_turn = state.failure.At(t_s);
      JointArray<Eigen::Matrix3d> glitch_turn;
      for (JointType j : JointsParentsFirst()) {
        const size_t at = static_cast<size_t>(Index(j));
        const auto parent = ParentJoint(j);
        if (!parent) {
          fitted[at] = pose[at] + state.view_offset;
          glitch_turn[at] = Eigen::Matrix3d::Identity();
          continue;
        }
        const size_t pk = static_cast<size_t>(Index(*parent));
        const JointState& js = state.joints[at];
        glitch_turn[at] =
            js.glitch_frames_left > 0
                ? Eigen::Matrix3d(glitch_turn[pk] * js.glitch_rotation)
                : glitch_turn[pk];
        if (static_cast<int>(at) == state.failure.part)
          glitch_turn[at] = failure_turn * glitch_turn[at];
        const Eigen::Vector3d w = js.wobble.value();
        const double wobble_angle = w.norm();
        const Eigen::Matrix3d wobble =
            wobble_angle > 0 ? Eigen::AngleAxisd(wobble_angle, w / wobble_angle)
                                   .toRotationMatrix()
                             : Eigen::Matrix3d::Identity();
        const bool arm = IsArmBelowShoulder(j);
        const Eigen::Matrix3d turn =
            arm ? arms_turn
                : Eigen::AngleAxisd(tracker.trunk.ForJoint(j),
                                    Eigen::Vector3d::UnitY())
                      .toRotationMatrix();
        Eigen::Vector3d bone = pose[at] - pose[pk];
        if (arm && !IsArmBelowShoulder(*parent)) {
          // The elbow where the arms' turn puts it, seen from the shoulder
          // as fitted, at the bone's length.
          const Eigen::Vector3d aim =
              turn.transpose() * (base + state.view_offset +
                                  arms_turn * (pose[at] - base) - fitted[pk]);
          if (aim.norm() > 1e-9) bone = aim.normalized() * bone.norm();
        }
        fitted[at] = fitted[pk] + turn * glitch_turn[at] * wobble *
                                      state.bone_bias[at] * bone;
      }
    }
    // One shared draw per hand and per foot: a hand's joints jitter as one
    // (their unit-variance jitter is this share shared, the rest their own).
    std::array<Eigen::Vector3d, 4> end_jitter;
    for (Eigen::Vector3d& v : end_jitter) {
      v = Eigen::Vector3d(n01(rng_), n01(rng_), n01(rng_));
      if (e.jitter_tail_probability[2] > 0 &&
          u01(rng_) < e.jitter_tail_probability[2]) {
        v *= e.jitter_tail_scale;
      }
    }
    const double shared_fraction = std::sqrt(e.end_jitter_shared_share);
    const double own_fraction = std::sqrt(1 - e.end_jitter_shared_share);
    const bool swapped = e.swap_when_behind && SeesBack(pose);
    Body body;
    body.tracking_id = state.tracking_id;
    for (int label = 0; label < kJointCount; ++label) {
      const JointType reported = JointAt(label);
      const JointType source = swapped ? MirrorJoint(reported) : reported;
      const size_t s = static_cast<size_t>(Index(source));
      JointObservation& out = body.joints[static_cast<size_t>(label)];
      JointState& js = state.joints[s];
      if (!in_view[s]) {
        out = {Eigen::Vector3d::Zero(), TrackingState::kNotTracked};
        js.inferred = false;
        continue;
      }
      const Eigen::Vector3d& truth = pose[s];
      // Hidden if the line of sight passes through any capsule that does
      // not contain the joint itself.
      bool hidden = false;
      for (size_t q = 0; q < snap.capsules.size() && !hidden; ++q) {
        for (const Capsule& c : snap.capsules[q]) {
          if (SegmentSegmentDistance(truth, truth, c.a, c.b) <= c.radius)
            continue;
          if (SegmentBlockedByCapsule(sensor_.position(), truth, c,
                                      e.occlusion_margin_m)) {
            hidden = true;
            break;
          }
        }
      }
      const Eigen::Vector3d to_sensor = sensor_.position() - truth;
      const double distance = to_sensor.norm();
      const size_t c = static_cast<size_t>(ClassOf(source));
      Eigen::Vector3d measured =
          fitted[s] + e.bias_toward_sensor_m[c] * to_sensor / distance +
          state.body_drift.value() + js.drift.value();
      const double sigma =
          e.JitterSigma(source, distance, snap.speeds_mps[k][s]);
      Eigen::Vector3d jitter(n01(rng_), n01(rng_), n01(rng_));
      if (e.jitter_tail_probability[c] > 0 &&
          u01(rng_) < e.jitter_tail_probability[c]) {
        jitter *= e.jitter_tail_scale;
      }
      if (const int g = EndGroup(source); g >= 0) {
        jitter = shared_fraction * end_jitter[static_cast<size_t>(g)] +
                 own_fraction * jitter;
      }
      measured += sigma * jitter;
      if (hidden) {
        if (!js.inferred) {
          std::uniform_real_distribution<double> mag(e.inferred_error_min_m,
                                                     e.inferred_error_max_m);
          js.inferred_offset = RandomUnit() * mag(rng_);
        }
        js.inferred = true;
        measured += js.inferred_offset;
      } else {
        js.inferred = false;
      }
      out = {sensor_from_world_ * measured,
             hidden ? TrackingState::kInferred : TrackingState::kTracked};
    }
    frame.bodies.push_back(body);
  }
  return frame;
}

void SensorSimulator::RunUntil(const Scene& scene, int64_t t_end_true_ns,
                               std::vector<SimulatedBodyFrame>* out) {
  const TimingParams& timing = params_.timing;
  const NetworkParams& net = params_.network;
  const double period_s = 1.0 / timing.frame_rate_hz;
  std::normal_distribution<double> jitter(0.0, timing.capture_jitter_s);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::exponential_distribution<double> extra(
      net.delay_jitter_s > 0 ? 1.0 / net.delay_jitter_s : 1e12);
  while (true) {
    const int64_t nominal_ns =
        phase_ns_ + SecondsToNanos(period_s * static_cast<double>(next_frame_));
    if (nominal_ns >= t_end_true_ns) break;
    const uint64_t sequence = next_frame_++;
    const int64_t capture_ns = nominal_ns + SecondsToNanos(jitter(rng_));
    if (u01(rng_) < timing.drop_probability) continue;
    SimulatedBodyFrame f;
    f.frame = Measure(scene, NanosToSeconds(capture_ns));
    f.frame.sequence = sequence;
    f.frame.t_client_ns = clock_.ToClient(capture_ns);
    f.t_true_ns = capture_ns;
    double delay = net.delay_s + extra(rng_);
    if (u01(rng_) < net.stall_probability) delay += net.stall_s;
    // TCP delivers in order: a frame cannot overtake a stalled one.
    f.t_arrival_ns =
        std::max(last_arrival_ns_, capture_ns + SecondsToNanos(delay));
    last_arrival_ns_ = f.t_arrival_ns;
    out->push_back(std::move(f));
  }
}

}  // namespace trimo
