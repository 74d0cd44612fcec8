#include "trimo/server/offline_fusion.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "trimo/fusion/body_fusion.h"
#include "trimo/fusion/people_tracker.h"
#include "trimo/io/recording.h"
#include "trimo/protocol/convert.h"
#include "trimo/sync/clock_sync.h"
#include "trimo/sync/frame_aligner.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct SensorState {
  Rigid3 world_from_sensor;
  PinholeCamera camera;
  int64_t clock_offset_ns = 0;
  double clock_drift = 0;
  bool has_pose = false;
  ClockSync sync;  // from recorded exchanges (server recordings)
  bool has_sync = false;
};

// Truth joints of every person at time t, linear between samples.
class TruthTrack {
 public:
  void Add(const wire::GroundTruthFrame& g) { frames_.push_back(g); }
  bool empty() const { return frames_.empty(); }
  std::vector<JointPositions> At(double t_s) const {
    std::vector<JointPositions> out;
    if (frames_.empty()) return out;
    const int64_t t = SecondsToNanos(t_s);
    auto it = std::lower_bound(frames_.begin(), frames_.end(), t,
                               [](const wire::GroundTruthFrame& g, int64_t x) {
                                 return g.t_true_ns() < x;
                               });
    if (it == frames_.end()) it = frames_.end() - 1;
    const wire::GroundTruthFrame& b = *it;
    const wire::GroundTruthFrame& a = it == frames_.begin() ? b : *(it - 1);
    const double span = static_cast<double>(b.t_true_ns() - a.t_true_ns());
    const double u =
        span > 0 ? std::clamp(static_cast<double>(t - a.t_true_ns()) / span,
                              0.0, 1.0)
                 : 0.0;
    for (const wire::PersonTruth& pb : b.people()) {
      const wire::PersonTruth* pa = nullptr;
      for (const wire::PersonTruth& q : a.people()) {
        if (q.person_id() == pb.person_id()) pa = &q;
      }
      if (pb.joints_size() != kJointCount) continue;
      JointPositions p;
      for (int j = 0; j < kJointCount; ++j) {
        const Eigen::Vector3d jb = ToEigen(pb.joints(j));
        const Eigen::Vector3d ja = pa && pa->joints_size() == kJointCount
                                       ? ToEigen(pa->joints(j))
                                       : jb;
        p[static_cast<size_t>(j)] = (1 - u) * ja + u * jb;
      }
      out.push_back(p);
    }
    return out;
  }

 private:
  std::vector<wire::GroundTruthFrame> frames_;
};

}  // namespace

StatusOr<OfflineFusionSummary> FuseRecordingOffline(
    const std::filesystem::path& in, const std::filesystem::path& out,
    const OfflineFusionOptions& options) {
  static const std::set<std::string> kMethods = {"trimo", "nls", "linear",
                                                 "geometric"};
  if (!kMethods.count(options.method)) {
    return InvalidArgumentError(
        fmt::format("unknown method '{}' (trimo, nls, linear or geometric)",
                    options.method));
  }
  if (!(options.rate_hz > 0 && options.rate_hz <= 1000)) {
    return InvalidArgumentError(
        fmt::format("rate {} Hz is not in (0, 1000]", options.rate_hz));
  }
  TRIMO_ASSIGN_OR_RETURN(RecordingContents contents, ReadRecording(in));
  OfflineFusionSummary summary;
  summary.tail_problem = contents.tail_problem;
  std::map<uint32_t, SensorState> sensors;
  TruthTrack truth;
  for (const wire::RecordEntry& e : contents.entries) {
    if (e.has_sensor_truth()) {
      const wire::SensorTruth& t = e.sensor_truth();
      SensorState& s = sensors[t.sensor_id()];
      s.world_from_sensor = FromWire(t.world_from_sensor());
      s.has_pose = true;
      s.camera.fx = t.intrinsics().fx();
      s.camera.fy = t.intrinsics().fy();
      s.camera.cx = t.intrinsics().cx();
      s.camera.cy = t.intrinsics().cy();
      s.camera.width = static_cast<int>(t.depth_width());
      s.camera.height = static_cast<int>(t.depth_height());
      s.clock_offset_ns = t.clock_offset_ns();
      s.clock_drift = t.clock_drift();
    } else if (e.has_ground_truth()) {
      truth.Add(e.ground_truth());
    } else if (e.has_message() && e.message().has_handshake()) {
      // A server recording: the sensor as it described itself.
      const wire::Handshake& h = e.message().handshake();
      SensorState& s = sensors[h.sensor_id()];
      s.camera = CameraFromWire(h.sensor());
      if (h.sensor().has_simulated_truth() && !s.has_pose) {
        s.world_from_sensor =
            FromWire(h.sensor().simulated_truth().world_from_sensor());
        s.has_pose = true;
      }
    } else if (e.has_message() && e.message().has_time_sync_reply()) {
      auto it = sensors.find(e.sensor_id());
      if (it == sensors.end()) continue;
      const wire::TimeSyncReply& r = e.message().time_sync_reply();
      it->second.sync.Add({r.t1_server_ns(), r.t2_client_ns(), r.t3_client_ns(),
                           e.t_server_ns()});
      it->second.has_sync = true;
    }
  }
  if (options.calibration) {
    for (auto& [id, s] : sensors) {
      const SensorCalibration* c = options.calibration->Find(id);
      if (!c) continue;
      s.world_from_sensor = c->world_from_sensor;
      s.has_pose = true;
    }
  }
  std::erase_if(sensors, [](const auto& kv) { return !kv.second.has_pose; });
  if (sensors.empty()) {
    return FailedPreconditionError(
        in.string() +
        " has no sensor poses: give a calibration file (--calibration) that "
        "lists its sensors, or fuse a simulated recording");
  }
  summary.has_ground_truth = !truth.empty();
  TRIMO_ASSIGN_OR_RETURN(
      auto writer,
      RecordingWriter::Create(
          out, fmt::format("fused by {} from {}", options.method, in.string()),
          options.overwrite));
  for (const wire::RecordEntry& e : contents.entries) {
    if (e.has_sensor_truth() || e.has_ground_truth())
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(e));
  }
  const double period_s = 1.0 / options.rate_hz;
  PeopleTracker tracker;
  std::set<uint64_t> ids;
  double error_sum = 0;
  uint64_t error_n = 0;
  std::map<std::string, std::pair<double, uint64_t>> by_joint;
  double next_tick = -1;
  FrameAligner aligner(SecondsToNanos(period_s));
  auto tick = [&](double t) -> Status {
    const std::vector<AlignedFrame> frames = aligner.Take(SecondsToNanos(t));
    std::vector<BodyView> views;
    for (const AlignedFrame& f : frames) {
      const SensorState& s = sensors.at(f.frame.sensor_id.value);
      for (const Body& b : f.frame.bodies) {
        views.push_back({f.frame.sensor_id.value, s.world_from_sensor, s.camera,
                         &b, NanosToSeconds(f.t_capture_server_ns)});
      }
    }
    if (views.empty()) return Status::Ok();
    const std::vector<FusedPerson> people = tracker.Update(t, views);
    wire::RecordEntry entry;
    entry.set_t_server_ns(SecondsToNanos(t));
    wire::FusedFrame* frame = entry.mutable_fused();
    frame->set_t_server_ns(SecondsToNanos(t));
    frame->set_method(options.method);
    double mean_capture = 0;
    for (const BodyView& v : views)
      mean_capture += v.t_s / static_cast<double>(views.size());
    const std::vector<JointPositions> true_people = truth.At(mean_capture);
    for (const FusedPerson& p : people) {
      ids.insert(p.id);
      std::array<std::optional<Eigen::Vector3d>, kJointCount> joints;
      if (options.method == "trimo") {
        for (int j = 0; j < kJointCount; ++j) {
          if (p.body.joints[static_cast<size_t>(j)].valid)
            joints[static_cast<size_t>(j)] =
                p.body.joints[static_cast<size_t>(j)].position;
        }
      } else {
        std::vector<BodyView> mine;
        for (size_t i : p.views) mine.push_back(views[i]);
        ThesisOptions to;
        to.method = options.method == "nls"      ? ThesisMethod::kNls
                    : options.method == "linear" ? ThesisMethod::kLinear
                                                 : ThesisMethod::kGeometric;
        joints = FuseBodyThesis(mine, to);
      }
      wire::FusedPersonMsg* m = frame->add_people();
      m->set_person_id(p.id);
      m->set_sensors(static_cast<uint32_t>(p.sensors));
      m->set_side_confidence(p.side_confidence);
      m->set_side_switches(static_cast<uint32_t>(p.side_switches));
      for (int j = 0; j < kJointCount; ++j) {
        wire::FusedJointMsg* jm = m->add_joints();
        const auto& q = joints[static_cast<size_t>(j)];
        jm->set_valid(q.has_value());
        if (q) SetVec3(*q, jm->mutable_position());
        const FusedJoint& fj = p.body.joints[static_cast<size_t>(j)];
        jm->set_views(static_cast<uint32_t>(fj.views_used));
        if (options.method == "trimo" && fj.valid)
          jm->set_sigma_m(std::sqrt(fj.covariance.trace() / 3));
      }
      // Against the nearest true person (by pelvis).
      if (!true_people.empty() && joints[0]) {
        const JointPositions* best = &true_people[0];
        for (const auto& tp : true_people) {
          if ((tp[0] - *joints[0]).norm() < ((*best)[0] - *joints[0]).norm())
            best = &tp;
        }
        for (int j = 0; j < kJointCount; ++j) {
          if (!joints[static_cast<size_t>(j)]) continue;
          const double err = (*joints[static_cast<size_t>(j)] -
                              (*best)[static_cast<size_t>(j)])
                                 .norm();
          error_sum += err;
          ++error_n;
          auto& bj = by_joint[std::string(JointName(JointAt(j)))];
          bj.first += err;
          ++bj.second;
        }
      }
    }
    ++summary.fused_frames;
    return writer->AppendEntry(entry);
  };
  size_t done = 0;
  for (const wire::RecordEntry& e : contents.entries) {
    if (options.progress && ++done % 2000 == 0)
      options.progress(static_cast<double>(done) /
                       static_cast<double>(contents.entries.size()));
    if (!e.has_message() || !e.message().has_body_frame()) continue;
    const double arrival = NanosToSeconds(e.t_server_ns());
    if (next_tick < 0) next_tick = arrival;
    // Tick t runs once arrivals have reached t + latency, so frames captured
    // before t but still on the wire are not lost to it.
    while (arrival >= next_tick + options.latency_s) {
      TRIMO_RETURN_IF_ERROR(tick(next_tick));
      next_tick += period_s;
    }
    auto frame = FromWire(e.message().body_frame());
    if (!frame.ok()) continue;  // a bad frame is skipped, the rest fused
    auto it = sensors.find(frame->sensor_id.value);
    if (it == sensors.end()) continue;
    const SensorState& s = it->second;
    ++summary.body_frames;
    // Client clock to server clock: by the recorded exchanges, or the
    // simulator's clock (t_client = offset + (1 + drift) t).
    const double t_capture =
        s.has_sync ? NanosToSeconds(s.sync.ClientToServer(frame->t_client_ns))
                   : NanosToSeconds(frame->t_client_ns - s.clock_offset_ns) /
                         (1 + s.clock_drift);
    const uint32_t id = frame->sensor_id.value;
    aligner.Push(id, {std::move(*frame), SecondsToNanos(t_capture)});
  }
  for (const auto& [id, n] : aligner.dropped())
    summary.dropped_by_sensor[id] = n;
  summary.people = ids.size();
  summary.mae_m = error_n ? error_sum / static_cast<double>(error_n) : 0;
  for (const auto& [name, v] : by_joint)
    summary.mae_by_joint_m[name] = v.first / static_cast<double>(v.second);
  TRIMO_RETURN_IF_ERROR(writer->Close());
  return summary;
}

}  // namespace trimo
