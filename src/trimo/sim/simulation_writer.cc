#include "trimo/sim/simulation_writer.h"

#include <fmt/format.h>

#include <algorithm>

#include "trimo/formats/recording.h"
#include "trimo/protocol/convert.h"
#include "trimo/protocol/framing.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct PendingRecord {
  int64_t t_ns;
  uint32_t sensor_id;
  uint64_t order;  // generation order, to break ties deterministically
  wire::RecordEntry entry;
};

}  // namespace

void DescribeSensorTruth(const VirtualSensor& sensor, const ClientClock& clock,
                         wire::SensorTruth* t) {
  t->set_sensor_id(sensor.id);
  ToWire(sensor.world_from_sensor, t->mutable_world_from_sensor());
  t->set_clock_offset_ns(clock.offset_ns);
  t->set_clock_drift(clock.drift);
  ToWire(sensor.camera, t->mutable_intrinsics());
  t->set_depth_width(static_cast<uint32_t>(sensor.camera.width));
  t->set_depth_height(static_cast<uint32_t>(sensor.camera.height));
}

void DescribeSimulatedSensor(const VirtualSensor& sensor, double frame_rate_hz,
                             wire::SensorDescription* out) {
  out->set_model(fmt::format("sim_{}", SensorModelName(sensor.model)));
  out->set_serial(fmt::format("sim-{}", sensor.id));
  wire::Intrinsics* in = out->mutable_depth_intrinsics();
  in->set_fx(sensor.camera.fx);
  in->set_fy(sensor.camera.fy);
  in->set_cx(sensor.camera.cx);
  in->set_cy(sensor.camera.cy);
  out->set_depth_width(static_cast<uint32_t>(sensor.camera.width));
  out->set_depth_height(static_cast<uint32_t>(sensor.camera.height));
  out->set_frame_rate_hz(frame_rate_hz);
  out->set_min_range_m(sensor.min_range_m);
  out->set_max_range_m(sensor.max_range_m);
  out->set_fov_horizontal_rad(sensor.camera.HorizontalFovRad());
  out->set_fov_vertical_rad(sensor.camera.VerticalFovRad());
}

StatusOr<SimulationSummary> WriteSimulation(
    const Scenario& scenario, const std::filesystem::path& out, bool overwrite,
    const std::function<void(double)>& progress) {
  if (const Status why = scenario.Check(); !why.ok())
    return InvalidArgumentError("scenario: " + why.message());
  TRIMO_ASSIGN_OR_RETURN(Rig rig, RigOf(scenario));
  TRIMO_ASSIGN_OR_RETURN(Scene scene, BuildScene(scenario));
  TRIMO_ASSIGN_OR_RETURN(
      auto writer, RecordingWriter::Create(
                       out,
                       fmt::format("simulated: rig {}, {} s, seed {}", rig.name,
                                   scenario.seconds, scenario.seed),
                       overwrite, /*created_unix_ns=*/0));
  SimulationSummary summary;
  summary.rig = rig.name;
  summary.seconds = scenario.seconds;

  std::vector<SensorSimulator> sims;
  std::vector<DepthRenderer> renderers;
  std::vector<std::mt19937_64> depth_rngs;
  RoomSpec room = scenario.depth.clutter ? RoomSpec::WithClutter() : RoomSpec();
  room.people = scenario.depth.people;
  for (const VirtualSensor& s : rig.sensors) {
    sims.emplace_back(s, scenario.params, scenario.seed);
    if (scenario.depth.every_n_frames > 0) {
      renderers.emplace_back(s, room, scenario.params.depth);
      depth_rngs.emplace_back(scenario.seed * 0x2545F4914F6CDD1DULL + s.id);
    }
    wire::RecordEntry truth;
    DescribeSensorTruth(s, sims.back().clock(), truth.mutable_sensor_truth());
    TRIMO_RETURN_IF_ERROR(writer->AppendEntry(truth));
    wire::Envelope hello;
    wire::Handshake* h = hello.mutable_handshake();
    h->set_protocol_version(kProtocolVersion);
    h->set_sensor_id(s.id);
    h->set_client_name(fmt::format("sim-client-{}", s.id));
    DescribeSimulatedSensor(s, scenario.params.timing.frame_rate_hz,
                            h->mutable_sensor());
    TRIMO_RETURN_IF_ERROR(writer->Append(0, s.id, hello));
  }

  const int64_t end_ns = SecondsToNanos(scenario.seconds);
  const int64_t window_ns = kNanosPerSecond;
  const double gt_period_s = 1.0 / scenario.ground_truth_rate_hz;
  uint64_t gt_index = 0, order = 0;
  std::vector<PendingRecord> pending;
  std::vector<SimulatedBodyFrame> frames;
  for (int64_t window_end = std::min(window_ns, end_ns);;
       window_end = std::min(window_end + window_ns, end_ns)) {
    for (size_t k = 0; k < sims.size(); ++k) {
      frames.clear();
      sims[k].RunUntil(scene, window_end, &frames);
      const uint32_t id = rig.sensors[k].id;
      for (SimulatedBodyFrame& f : frames) {
        PendingRecord r{f.t_arrival_ns, id, order++, {}};
        r.entry.set_t_server_ns(f.t_arrival_ns);
        r.entry.set_sensor_id(id);
        ToWire(f.frame, r.entry.mutable_message()->mutable_body_frame());
        pending.push_back(std::move(r));
        ++summary.body_frames_by_sensor[id];
        auto& states = summary.joint_states_by_sensor[id];
        for (const Body& body : f.frame.bodies) {
          for (const JointObservation& j : body.joints)
            ++states[static_cast<size_t>(j.state)];
        }
        if (scenario.depth.every_n_frames > 0 &&
            f.frame.sequence %
                    static_cast<uint64_t>(scenario.depth.every_n_frames) ==
                0) {
          const DepthImage img = renderers[k].Render(
              scene, NanosToSeconds(f.t_true_ns), depth_rngs[k]);
          PendingRecord d{f.t_arrival_ns, id, order++, {}};
          d.entry.set_t_server_ns(f.t_arrival_ns);
          d.entry.set_sensor_id(id);
          wire::DepthFrame* df =
              d.entry.mutable_message()->mutable_depth_frame();
          df->set_sensor_id(id);
          df->set_t_client_ns(f.frame.t_client_ns);
          df->set_sequence(f.frame.sequence);
          df->set_width(static_cast<uint32_t>(img.width));
          df->set_height(static_cast<uint32_t>(img.height));
          df->set_depth_mm(DepthToWireBytes(img.depth_mm));
          pending.push_back(std::move(d));
          ++summary.depth_frames_by_sensor[id];
        }
      }
    }
    while (true) {
      const double t = gt_period_s * static_cast<double>(gt_index);
      const int64_t t_ns = SecondsToNanos(t);
      if (t_ns >= window_end) break;
      ++gt_index;
      PendingRecord g{t_ns, 0, order++, {}};
      g.entry.set_t_server_ns(t_ns);
      wire::GroundTruthFrame* gt = g.entry.mutable_ground_truth();
      gt->set_t_true_ns(t_ns);
      for (size_t p = 0; p < scene.person_count(); ++p) {
        if (!scene.Present(p, t)) continue;
        wire::PersonTruth* person = gt->add_people();
        person->set_person_id(static_cast<uint32_t>(p + 1));
        for (const Eigen::Vector3d& j : scene.PoseInWorld(p, t))
          SetVec3(j, person->add_joints());
      }
      if (scene.WandPresent(t)) {
        gt->set_wand_present(true);
        SetVec3(scene.wand()->TipAt(t), gt->mutable_wand_tip());
      }
      pending.push_back(std::move(g));
      ++summary.ground_truth_frames;
    }
    // Everything generated later has a time at or after window_end, so all
    // pending records before it can be written in order now.
    std::sort(pending.begin(), pending.end(),
              [](const PendingRecord& a, const PendingRecord& b) {
                return std::tie(a.t_ns, a.sensor_id, a.order) <
                       std::tie(b.t_ns, b.sensor_id, b.order);
              });
    const bool last = window_end >= end_ns;
    size_t written = 0;
    for (; written < pending.size(); ++written) {
      if (!last && pending[written].t_ns >= window_end) break;
      TRIMO_RETURN_IF_ERROR(writer->AppendEntry(pending[written].entry));
    }
    pending.erase(pending.begin(),
                  pending.begin() + static_cast<std::ptrdiff_t>(written));
    if (progress)
      progress(static_cast<double>(window_end) / static_cast<double>(end_ns));
    if (last) break;
  }
  summary.records = writer->records_written();
  summary.bytes = writer->bytes_written();
  TRIMO_RETURN_IF_ERROR(writer->Close());
  return summary;
}

}  // namespace trimo
