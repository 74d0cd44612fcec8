#include "trimo/report/view_consistency.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "trimo/formats/recording_clocks.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/quantile.h"

namespace trimo {
namespace {

// Frames are paired within half a frame at 30 Hz.
constexpr int64_t kPairWindowNs = 16'666'667;

struct Frame {
  int64_t t_ns;
  const Body* body;  // nullptr: no body, or more than one
};

// The points two sensors saw of one joint at the same instants, each in
// its own sensor's space.
struct Points {
  std::vector<Eigen::Vector3d> a, b;
};

PairAgreement Agreement(uint32_t a, uint32_t b, const std::string& joint,
                        const Points& p, const Rigid3& world_from_a,
                        const Rigid3& world_from_b, const Rigid3& a_from_b) {
  PairAgreement out;
  out.a = a;
  out.b = b;
  out.joint = joint;
  out.pairs = p.a.size();
  if (p.a.empty()) return out;
  std::vector<double> calibrated, fitted;
  for (size_t i = 0; i < p.a.size(); ++i) {
    calibrated.push_back(
        (world_from_a * p.a[i] - world_from_b * p.b[i]).norm());
    fitted.push_back((p.a[i] - a_from_b * p.b[i]).norm());
  }
  out.median_m = Quantile(calibrated, 0.5);
  out.p90_m = Quantile(calibrated, 0.9);
  out.fit_median_m = Quantile(fitted, 0.5);
  out.fit_p90_m = Quantile(std::move(fitted), 0.9);
  return out;
}

}  // namespace

StatusOr<ViewConsistency> MeasureViewConsistency(
    const RecordingContents& recording,
    const std::optional<Calibration>& calibration) {
  RecordingClocks clocks;
  std::map<uint32_t, Rigid3> recorded, truth;
  std::map<uint32_t, std::vector<BodyFrame>> frames;
  for (const wire::RecordEntry& e : recording.entries) {
    clocks.Add(e);
    if (e.has_sensor_pose() && !e.sensor_pose().removed()) {
      recorded[e.sensor_pose().sensor_id()] =
          FromWire(e.sensor_pose().world_from_sensor());
    } else if (e.has_sensor_truth()) {
      truth[e.sensor_truth().sensor_id()] =
          FromWire(e.sensor_truth().world_from_sensor());
    } else if (e.has_message() && e.message().has_handshake() &&
               e.message().handshake().sensor().has_simulated_truth()) {
      truth[e.message().handshake().sensor_id()] =
          FromWire(e.message()
                       .handshake()
                       .sensor()
                       .simulated_truth()
                       .world_from_sensor());
    } else if (e.has_message() && e.message().has_body_frame()) {
      auto f = FromWire(e.message().body_frame());
      if (f.ok()) frames[f->sensor_id.value].push_back(std::move(*f));
    }
  }
  for (auto& [id, list] : frames)
    for (BodyFrame& f : list)
      f.t_client_ns = clocks.ToRecordingTime(id, f.t_client_ns);
  std::map<uint32_t, Rigid3> poses;
  std::string source;
  if (calibration) {
    for (const SensorCalibration& s : calibration->sensors)
      poses[s.sensor_id] = s.world_from_sensor;
    source = "the calibration given";
  } else if (!recorded.empty()) {
    poses = recorded;
    source = "the poses the live session used last";
  } else {
    poses = truth;
    source = "the simulator's true poses";
  }
  TRIMO_ASSIGN_OR_RETURN(ViewConsistency out,
                         MeasureViewAgreement(frames, poses, calibration));
  out.poses = source;
  return out;
}

StatusOr<ViewConsistency> MeasureViewAgreement(
    const std::map<uint32_t, std::vector<BodyFrame>>& body_frames,
    const std::map<uint32_t, Rigid3>& given_poses,
    const std::optional<Calibration>& calibration) {
  ViewConsistency out;
  std::map<uint32_t, Rigid3> poses = given_poses;
  std::map<uint32_t, std::vector<Frame>> frames;
  for (const auto& [id, list] : body_frames) {
    for (const BodyFrame& f : list)
      frames[id].push_back(
          {f.t_client_ns, f.bodies.size() == 1 ? &f.bodies[0] : nullptr});
  }
  for (auto& [id, list] : frames)
    std::sort(list.begin(), list.end(),
              [](const Frame& x, const Frame& y) { return x.t_ns < y.t_ns; });

  // Each sensor's share of the instants anyone saw a body.
  std::vector<int64_t> seen;
  for (const auto& [id, list] : frames)
    for (const Frame& f : list)
      if (f.body) seen.push_back(f.t_ns);
  std::sort(seen.begin(), seen.end());
  std::vector<int64_t> instants;  // one per frame time, merged in a window
  for (int64_t t : seen)
    if (instants.empty() || t - instants.back() > kPairWindowNs)
      instants.push_back(t);
  auto nearest = [](const std::vector<Frame>& list, int64_t t) -> const Frame* {
    auto it =
        std::lower_bound(list.begin(), list.end(), t,
                         [](const Frame& f, int64_t x) { return f.t_ns < x; });
    const Frame* best = nullptr;
    for (auto c : {it, it == list.begin() ? it : std::prev(it)}) {
      if (c == list.end()) continue;
      if (std::abs(c->t_ns - t) > kPairWindowNs) continue;
      if (!best || std::abs(c->t_ns - t) < std::abs(best->t_ns - t)) best = &*c;
    }
    return best;
  };
  for (const auto& [id, list] : frames) {
    SensorConsistency s;
    s.id = id;
    uint64_t in_view = 0;
    for (const Frame& f : list) s.body_frames += f.body != nullptr;
    for (int64_t t : instants) {
      const Frame* f = nearest(list, t);
      in_view += f && f->body;
    }
    s.in_view_share = instants.empty()
                          ? 0
                          : static_cast<double>(in_view) /
                                static_cast<double>(instants.size());
    if (calibration) {
      if (const SensorCalibration* c = calibration->Find(id)) {
        s.position_uncertainty_m = c->position_uncertainty_m;
        s.rotation_uncertainty_deg = c->rotation_uncertainty_deg;
      }
    }
    out.sensors.push_back(s);
  }

  std::map<JointType, std::vector<double>> joint_calibrated, joint_fitted;
  for (auto ia = frames.begin(); ia != frames.end(); ++ia) {
    for (auto ib = std::next(ia); ib != frames.end(); ++ib) {
      const uint32_t a = ia->first, b = ib->first;
      if (!poses.count(a) || !poses.count(b)) continue;
      Points all;
      JointArray<Points> per_joint{};
      uint64_t frame_pairs = 0, mirrored = 0;
      for (const Frame& fa : ia->second) {
        if (!fa.body) continue;
        const Frame* fb = nearest(ib->second, fa.t_ns);
        if (!fb || !fb->body) continue;
        // A tracker that sees a person's back takes it for their front and
        // swaps left and right: b's labels as they are, or mirrored,
        // whichever puts its joints nearer a's.
        auto cost = [&](bool mirror) {
          double sum = 0;
          for (JointType j : AllJoints()) {
            const JointObservation& oa = fa.body->joints[j];
            const JointObservation& ob =
                fb->body->joints[mirror ? MirrorJoint(j) : j];
            if (oa.state == TrackingState::kTracked &&
                ob.state == TrackingState::kTracked)
              sum += (poses[a] * oa.position_in_sensor -
                      poses[b] * ob.position_in_sensor)
                         .norm();
          }
          return sum;
        };
        const bool mirror = cost(true) < cost(false);
        ++frame_pairs;
        mirrored += mirror;
        for (JointType j : AllJoints()) {
          const JointObservation& oa = fa.body->joints[j];
          const JointObservation& ob =
              fb->body->joints[mirror ? MirrorJoint(j) : j];
          if (oa.state != TrackingState::kTracked ||
              ob.state != TrackingState::kTracked)
            continue;
          all.a.push_back(oa.position_in_sensor);
          all.b.push_back(ob.position_in_sensor);
          per_joint[j].a.push_back(oa.position_in_sensor);
          per_joint[j].b.push_back(ob.position_in_sensor);
        }
      }
      if (all.a.size() < 10) continue;
      const Rigid3 a_from_b = FitRigid(all.a, all.b);
      PairAgreement pooled =
          Agreement(a, b, "all", all, poses[a], poses[b], a_from_b);
      pooled.mirrored_share =
          static_cast<double>(mirrored) / static_cast<double>(frame_pairs);
      out.pairs.push_back(pooled);
      if (pooled.fit_median_m > 0)
        out.worst_ratio =
            std::max(out.worst_ratio, pooled.median_m / pooled.fit_median_m);
      for (JointType j : AllJoints()) {
        const Points& p = per_joint[j];
        for (size_t i = 0; i < p.a.size(); ++i) {
          joint_calibrated[j].push_back(
              (poses[a] * p.a[i] - poses[b] * p.b[i]).norm());
          joint_fitted[j].push_back((p.a[i] - a_from_b * p.b[i]).norm());
        }
      }
    }
  }
  if (out.pairs.empty()) {
    return FailedPreconditionError(
        poses.size() < 2
            ? "no poses for two sensors: give a calibration file "
              "(--calibration), or a recording with poses"
            : "no two sensors saw one person at the same instants (frames "
              "within 1/60 s, one body in each)");
  }
  for (JointType j : AllJoints()) {
    auto& c = joint_calibrated[j];
    if (c.empty()) continue;
    PairAgreement p;
    p.joint = std::string(JointName(j));
    p.pairs = c.size();
    p.median_m = Quantile(c, 0.5);
    p.p90_m = Quantile(c, 0.9);
    p.fit_median_m = Quantile(joint_fitted[j], 0.5);
    p.fit_p90_m = Quantile(joint_fitted[j], 0.9);
    out.joints.push_back(p);
  }
  return out;
}

void AddFusedShares(const RecordingContents& fused,
                    ViewConsistency* consistency) {
  std::map<uint32_t, uint64_t> by_sensor;
  uint64_t people = 0;
  for (const wire::RecordEntry& e : fused.entries) {
    if (!e.has_fused()) continue;
    for (const wire::FusedPersonMsg& p : e.fused().people()) {
      ++people;
      for (uint32_t id : p.view_sensor_ids()) ++by_sensor[id];
    }
  }
  if (people == 0) return;
  for (SensorConsistency& s : consistency->sensors) {
    s.fused_share =
        static_cast<double>(by_sensor[s.id]) / static_cast<double>(people);
  }
}

}  // namespace trimo
