#include "trimo/server/offline_fusion.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "trimo/formats/ground_truth.h"
#include "trimo/formats/recording.h"
#include "trimo/formats/recording_clocks.h"
#include "trimo/protocol/convert.h"
#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct SensorState {
  Rigid3 world_from_sensor;
  PinholeCamera camera;
  bool has_pose = false;
};

// The largest distance between the joints of two fused frames, or nothing
// when they differ in their people or in which joints are valid.
std::optional<double> FusedFrameDifference(const wire::FusedFrame& a,
                                           const wire::FusedFrame& b) {
  if (a.people_size() != b.people_size()) return std::nullopt;
  double worst = 0;
  for (int i = 0; i < a.people_size(); ++i) {
    const wire::FusedPersonMsg& pa = a.people(i);
    const wire::FusedPersonMsg& pb = b.people(i);
    if (pa.person_id() != pb.person_id() ||
        pa.joints_size() != pb.joints_size())
      return std::nullopt;
    for (int j = 0; j < pa.joints_size(); ++j) {
      if (pa.joints(j).valid() != pb.joints(j).valid()) return std::nullopt;
      if (!pa.joints(j).valid()) continue;
      worst = std::max(worst, (ToEigen(pa.joints(j).position()) -
                               ToEigen(pb.joints(j).position()))
                                  .norm());
    }
  }
  return worst;
}

}  // namespace

Status OfflineFusionOptions::Check() const {
  TRIMO_RETURN_IF_ERROR(ParseFusionMethod(method).status());
  if (rate_hz)
    TRIMO_RETURN_IF_ERROR(
        CheckOption("rate_hz", *rate_hz, OptionRange::Within(0, 1000)));
  if (lag_s)
    TRIMO_RETURN_IF_ERROR(
        CheckOption("lag_s", *lag_s, OptionRange::Within(0, 2)));
  return Status::Ok();
}

StatusOr<OfflineFusionSummary> FuseRecordingOffline(
    const std::filesystem::path& in, const std::filesystem::path& out,
    const OfflineFusionOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  TRIMO_ASSIGN_OR_RETURN(const FusionMethod method,
                         ParseFusionMethod(options.method));
  TRIMO_ASSIGN_OR_RETURN(RecordingContents contents, ReadRecording(in));
  OfflineFusionSummary summary;
  summary.tail_problem = contents.tail_problem;
  std::map<uint32_t, SensorState> sensors;
  GroundTruthTrack truth;
  std::optional<wire::FusionSettings> live_settings;
  // The live session's fused frames of this method, by instant.
  std::map<int64_t, const wire::FusedFrame*> live_frames;
  std::vector<wire::GroundTruthFrame> live_truth;
  RecordingClocks clocks;
  for (const wire::RecordEntry& e : contents.entries) {
    clocks.Add(e);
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
    } else if (e.has_ground_truth()) {
      truth.Add(e.ground_truth());
    } else if (e.has_fusion_settings()) {
      live_settings = e.fusion_settings();
    } else if (e.has_fused()) {
      if (e.fused().method() == FusionMethodName(method))
        live_frames[e.fused().t_server_ns()] = &e.fused();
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
    } else if (e.has_message() && e.message().has_body_frame() &&
               e.message().body_frame().has_simulated_truth() &&
               e.t_capture_server_ns() != 0) {
      // A live session with simulated sensors: the truth each frame
      // carried, at its capture instant in server time.
      wire::GroundTruthFrame g = e.message().body_frame().simulated_truth();
      g.set_t_true_ns(e.t_capture_server_ns());
      live_truth.push_back(std::move(g));
    }
  }
  // A live session's recording says how it fused: the same again.
  summary.live_session = live_settings.has_value();
  if (summary.live_session && truth.empty()) {
    std::sort(
        live_truth.begin(), live_truth.end(),
        [](const wire::GroundTruthFrame& a, const wire::GroundTruthFrame& b) {
          return a.t_true_ns() < b.t_true_ns();
        });
    for (const wire::GroundTruthFrame& g : live_truth) truth.Add(g);
  }
  FusionPipelineOptions po;
  po.method = method;
  po.rate_hz = options.rate_hz.value_or(live_settings ? live_settings->rate_hz()
                                                      : po.rate_hz);
  po.lag_s =
      options.lag_s.value_or(live_settings ? live_settings->lag_s() : 0.0);
  po.align =
      options.align.value_or(live_settings ? live_settings->align() : true);
  TRIMO_RETURN_IF_ERROR(po.Check());
  std::set<uint32_t> calibrated;
  if (options.calibration) {
    for (auto& [id, s] : sensors) {
      const SensorCalibration* c = options.calibration->Find(id);
      if (!c) continue;
      s.world_from_sensor = c->world_from_sensor;
      s.has_pose = true;
      calibrated.insert(id);
    }
  }
  if (std::none_of(sensors.begin(), sensors.end(),
                   [](const auto& kv) { return kv.second.has_pose; })) {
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
  // The frame the fused joints are in: the calibration given, or the
  // input's (as the live session recorded it, or the simulator's).
  {
    const RecordingSummary input = Summarize(contents);
    wire::RecordEntry e;
    if (options.calibration) {
      e.mutable_world_frame()->set_frame(
          std::string(WorldFrameName(options.calibration->world_frame)));
      e.mutable_world_frame()->set_description(
          options.calibration->world_frame_description);
    } else if (!input.world_frame.empty()) {
      e.mutable_world_frame()->set_frame(input.world_frame);
      e.mutable_world_frame()->set_description(input.world_frame_description);
    }
    if (e.has_world_frame()) TRIMO_RETURN_IF_ERROR(writer->AppendEntry(e));
  }
  for (const wire::RecordEntry& e : contents.entries) {
    if (e.has_sensor_truth() || e.has_ground_truth())
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(e));
  }
  if (summary.live_session && !live_truth.empty()) {
    for (const wire::GroundTruthFrame& g : live_truth) {
      wire::RecordEntry e;
      e.set_t_server_ns(g.t_true_ns());
      *e.mutable_ground_truth() = g;
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(e));
    }
  }
  FusionPipeline pipeline(po);
  // A live session's poses are set as it set them; otherwise (and for the
  // sensors a calibration places) once, before the first frame.
  for (const auto& [id, s] : sensors) {
    if (s.has_pose && (!summary.live_session || calibrated.count(id)))
      pipeline.SetSensor(id, s.world_from_sensor, s.camera);
  }
  std::set<uint64_t> ids;
  double error_sum = 0;
  uint64_t error_n = 0;
  std::map<std::string, std::pair<double, uint64_t>> by_joint;
  std::vector<FusedInstant> instants;
  auto write = [&]() -> Status {
    for (const FusedInstant& instant : instants) {
      wire::RecordEntry entry;
      entry.set_t_server_ns(instant.t_ns);
      wire::FusedFrame* frame = entry.mutable_fused();
      ToWire(instant, method, frame);
      ++summary.fused_frames;
      if (auto live = live_frames.find(instant.t_ns);
          live != live_frames.end()) {
        const std::optional<double> d =
            FusedFrameDifference(*live->second, *frame);
        if (d) {
          ++summary.live_frames_matched;
          summary.live_max_difference_m =
              std::max(summary.live_max_difference_m, *d);
        }
      }
      const std::vector<JointPositions> true_people =
          truth.At(NanosToSeconds(instant.t_ns));
      for (const FusedPerson& p : instant.people) {
        ids.insert(p.id);
        const FusedJoint& pelvis = p.body.joints[0];
        if (!pelvis.valid) continue;
        // Against the nearest true person (by pelvis).
        const JointPositions* best =
            NearestByPelvis(true_people, pelvis.position);
        if (!best) continue;
        for (size_t j = 0; j < static_cast<size_t>(kJointCount); ++j) {
          const FusedJoint& fj = p.body.joints[j];
          if (!fj.valid) continue;
          const double err = (fj.position - (*best)[j]).norm();
          error_sum += err;
          ++error_n;
          auto& bj =
              by_joint[std::string(JointName(JointAt(static_cast<int>(j))))];
          bj.first += err;
          ++bj.second;
        }
      }
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(entry));
    }
    instants.clear();
    return Status::Ok();
  };
  size_t done = 0;
  for (const wire::RecordEntry& e : contents.entries) {
    if (options.progress && ++done % 2000 == 0)
      options.progress(static_cast<double>(done) /
                       static_cast<double>(contents.entries.size()));
    if (e.has_sensor_pose() && summary.live_session) {
      const wire::SensorPose& p = e.sensor_pose();
      if (calibrated.count(p.sensor_id())) continue;
      if (p.removed()) {
        pipeline.RemoveSensor(p.sensor_id());
      } else {
        pipeline.SetSensor(p.sensor_id(), FromWire(p.world_from_sensor()),
                           sensors[p.sensor_id()].camera);
      }
      continue;
    }
    if (!e.has_message() || !e.message().has_body_frame()) continue;
    // A live session fused only the frames it stamped.
    if (summary.live_session && e.t_capture_server_ns() == 0) continue;
    auto frame = FromWire(e.message().body_frame());
    if (!frame.ok()) continue;  // a bad frame is skipped, the rest fused
    if (!sensors.count(frame->sensor_id.value)) continue;
    ++summary.body_frames;
    // Client clock to server clock: as the live session had it, or by the
    // recorded exchanges, the import's offset or the simulator's clock.
    const int64_t t_capture =
        summary.live_session ? e.t_capture_server_ns()
                             : clocks.ToRecordingTime(frame->sensor_id.value,
                                                      frame->t_client_ns);
    pipeline.Push(std::move(*frame), t_capture, &instants);
    TRIMO_RETURN_IF_ERROR(write());
  }
  pipeline.Flush(&instants);
  TRIMO_RETURN_IF_ERROR(write());
  summary.live_frames = live_frames.size();
  for (const auto& [id, n] : pipeline.dropped())
    summary.dropped_by_sensor[id] = n;
  summary.people = ids.size();
  summary.mae_m = error_n ? error_sum / static_cast<double>(error_n) : 0;
  for (const auto& [name, v] : by_joint)
    summary.mae_by_joint_m[name] = v.first / static_cast<double>(v.second);
  TRIMO_RETURN_IF_ERROR(writer->Close());
  return summary;
}

}  // namespace trimo
