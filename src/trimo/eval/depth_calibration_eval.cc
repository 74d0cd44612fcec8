// Wand calibration with the server finding the wand in clients' depth
// frames (as for bridges from vendors' SDKs) against clients finding it
// themselves: a live session over TCP on loopback, the capture server and
// one simulated client per sensor in this process, the same scene and
// seed for every way; per way the sensors' pose errors, the server's CPU
// while the wand is waved (its io thread and the wand finder's thread),
// and how late body frames reach the server meanwhile.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <string>

#include "trimo/calib/world_frame_error.h"
#include "trimo/client/sources.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/sim_client_threads.h"
#include "trimo/server/calibration_session.h"
#include "trimo/server/capture_server.h"
#include "trimo/sim/rig.h"
#include "trimo/util/histogram.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

struct Way {
  std::string name;
  WandDetectionSite site;
  double depth_rate_hz;  // server: frames asked for; client: searched
  // The simulated user sets the wand on the floor marks (else never: the
  // world frame is a fallback's, levelled by the floor in the depth).
  bool floor_marks = true;
};

// How late three things were while the wand was waved: a message for the
// server's io thread, the io thread's handling of a depth frame, and body
// frames from capture to arrival. Their keys in the rows and their headers
// in the table, in WayResult::lateness's order.
struct LatenessKind {
  const char* key;
  const char* header;
  int precision;
};
constexpr LatenessKind kLateness[] = {{"io_wait", "io wait", 2},
                                      {"depth_io", "io/depth", 2},
                                      {"arrival", "body late", 1}};
struct Lateness {
  double p99_ms = 0, max_ms = 0;
};
Lateness LatenessOf(const LogHistogram& seconds) {
  return {1000 * seconds.Quantile(0.99), 1000 * seconds.max()};
}

struct WayResult {
  WorldFrame world_frame = WorldFrame::kReferenceSensor;
  double worst_mm = 0, worst_deg = 0, mean_positions = 0;
  // The world frame against the true one (eval/world_frame_error.h).
  double frame_tilt_deg = 0, frame_origin_m = 0;
  double server_cores = 0;  // CPU seconds a second, while waving
  double finder_ms_per_frame = 0;
  uint64_t finder_dropped = 0;
  std::array<Lateness, std::size(kLateness)> lateness;
};

// How long a message arriving at a random moment waits for the io thread:
// a timer due every millisecond, and how late each of its runs is, while
// the wand is waved.
class IoWaitProbe {
 public:
  explicit IoWaitProbe(boost::asio::io_context& io) : timer_(io) {}
  void Start() {
    on_ = true;
    Arm(SteadyNowNanos());
  }
  void Stop() {
    on_ = false;
    timer_.cancel();
  }
  const LogHistogram& lateness_s() const { return lateness_s_; }

 private:
  void Arm(int64_t now) {
    due_ns_ = now + kNanosPerMilli;
    timer_.expires_after(std::chrono::milliseconds(1));
    timer_.async_wait([this](boost::system::error_code ec) {
      if (ec || !on_) return;
      const int64_t t = SteadyNowNanos();
      lateness_s_.Add(std::max(0.0, NanosToSeconds(t - due_ns_)));
      Arm(t);
    });
  }
  boost::asio::steady_timer timer_;
  bool on_ = false;
  int64_t due_ns_ = 0;
  LogHistogram lateness_s_;
};

StatusOr<WayResult> RunWay(const EvalOptions& options, const std::string& rig,
                           int sensors, const Way& way, double wave_s) {
  boost::asio::io_context io;
  CaptureServerOptions so = LoopbackServerOptions("depth-calibration-eval");
  so.wand_detection = way.site;
  so.depth_rate_hz = way.depth_rate_hz;
  CaptureServer server(io, so);
  TRIMO_RETURN_IF_ERROR(server.Start());
  std::vector<SimSourceOptions> sources;
  for (int i = 0; i < sensors; ++i) {
    SimSourceOptions sim;
    sim.rig = rig;
    sim.sensor_index = i;
    sim.seed = options.seed;
    sim.motion = options.motion.empty() ? "walk_arm_swing" : options.motion;
    sim.seconds = wave_s + 60;  // until the server ends the session
    sim.wand_rate_hz =
        way.site == WandDetectionSite::kClient ? way.depth_rate_hz : 15;
    if (!way.floor_marks)
      sim.floor_marks = SimSourceOptions::FloorMarking::kNever;
    sources.push_back(sim);
  }
  SimClientThreads clients(server.port(), so.token, std::move(sources));
  CalibrationSessionOptions co;
  co.sensors = sensors;
  co.settle_s = 2;
  co.wave_s = wave_s;
  co.connect_timeout_s = 30;
  co.fuse_after = false;
  double cpu_at_start = 0, finder_at_start = 0;
  int64_t wall_at_start = 0;
  WayResult out;
  IoWaitProbe probe(io);
  CalibrationSession session(
      io, server, co, [&](const CalibrationSession::Event& e) {
        using Kind = CalibrationSession::Event::Kind;
        if (e.kind == Kind::kStarted) {
          cpu_at_start = ThreadCpuSeconds();
          finder_at_start = server.depth_wand_stats().cpu_s;
          wall_at_start = SteadyNowNanos();
          probe.Start();
        } else if (e.kind == Kind::kSolving) {
          probe.Stop();
          const double wall = NanosToSeconds(SteadyNowNanos() - wall_at_start);
          const DepthWandFinder::Stats f = server.depth_wand_stats();
          out.server_cores =
              (ThreadCpuSeconds() - cpu_at_start + f.cpu_s - finder_at_start) /
              std::max(wall, 1e-9);
          const uint64_t frames = f.searched + f.background + f.mismatched;
          out.finder_ms_per_frame =
              frames > 0 ? 1000 * f.cpu_s / static_cast<double>(frames) : 0;
          out.finder_dropped = f.dropped;
          int positions = 0;
          for (const auto& [id, p] : e.progress) positions += p.wand_positions;
          out.mean_positions =
              static_cast<double>(positions) /
              static_cast<double>(std::max<size_t>(1, e.progress.size()));
        } else if (e.kind == Kind::kSolved || e.kind == Kind::kFailed) {
          server.Stop();
          boost::asio::post(io, [&]() { io.stop(); });
        }
      });
  session.Start();
  io.run();
  TRIMO_RETURN_IF_ERROR(clients.Join());
  if (!session.result()) return InternalError("the session never ended");
  TRIMO_ASSIGN_OR_RETURN(const Calibration c, *session.result());
  const std::map<uint32_t, Rigid3>& truth = session.simulated_poses();
  // Without the floor marks the poses are in a fallback's frame: they are
  // compared with the truth relative to the first sensor, so that the row
  // still says how well the sensors are placed relative to each other.
  out.world_frame = c.world_frame;
  Rigid3 truth_from_calibrated;
  if (c.world_frame != WorldFrame::kFloorMarks && !c.sensors.empty() &&
      truth.count(c.sensors[0].sensor_id) > 0)
    truth_from_calibrated = truth.at(c.sensors[0].sensor_id) *
                            c.sensors[0].world_from_sensor.Inverse();
  for (const SensorCalibration& s : c.sensors) {
    const auto t = truth.find(s.sensor_id);
    if (t == truth.end()) continue;
    const Rigid3 pose = truth_from_calibrated * s.world_from_sensor;
    out.worst_mm = std::max(
        out.worst_mm, 1000 * (pose.translation - t->second.translation).norm());
    out.worst_deg = std::max(
        out.worst_deg, RotationAngleBetween(pose, t->second) * 180 / M_PI);
  }
  const WorldFrameError frame = MeasureWorldFrame(c, truth);
  out.frame_tilt_deg = frame.tilt_deg;
  out.frame_origin_m = frame.origin_m;
  const LatencyStats& l = server.latency();
  out.lateness = {LatenessOf(probe.lateness_s()), LatenessOf(l.depth_io_s),
                  LatenessOf(l.capture_to_arrival_s)};
  return out;
}

}  // namespace

StatusOr<EvalTable> EvalDepthCalibration(const EvalOptions& options) {
  EvalTable t;
  t.name = "depth-calibration";
  t.title =
      "Wand calibration with the wand found by the clients and by the server "
      "in their depth frames (live, TCP on loopback)";
  t.columns = {{"rig", "rig"},
               {"way", "wand found by"},
               {"world", "world frame"},
               {"worst_mm", "worst pose mm", 1, 1},
               {"worst_deg", "worst deg", 1, 3},
               {"frame_tilt_deg", "frame tilt deg", 1, 2},
               {"frame_origin_m", "frame origin mm", 1000, 1},
               {"positions", "positions/sensor", 1, 0},
               {"server_cores", "server cores", 1, 2},
               {"finder_ms", "finder ms/frame", 1, 1},
               {"finder_dropped", "frames dropped", 1, 0}};
  for (const LatenessKind& k : kLateness) {
    for (const char* q : {"p99", "max"}) {
      t.columns.push_back({fmt::format("{}_{}_ms", k.key, q),
                           fmt::format("{} {} ms", k.header, q), 1,
                           k.precision});
    }
  }
  const double wave_s = options.seconds > 0 ? options.seconds : 20;
  const std::vector<std::string> rigs =
      options.rig.empty() ? std::vector<std::string>{"thesis4", "ring8"}
                          : std::vector<std::string>{options.rig};
  const std::vector<Way> ways = {
      {"client (15 Hz)", WandDetectionSite::kClient, 15},
      {"client (10 Hz)", WandDetectionSite::kClient, 10},
      {"server, depth 5 Hz", WandDetectionSite::kServer, 5},
      {"server, depth 10 Hz", WandDetectionSite::kServer, 10},
      {"client (15 Hz), no floor marks", WandDetectionSite::kClient, 15, false},
      {"server, depth 5 Hz, no floor marks", WandDetectionSite::kServer, 5,
       false}};
  size_t done = 0;
  for (const std::string& rig_name : rigs) {
    TRIMO_ASSIGN_OR_RETURN(const Rig rig, LoadRig(rig_name));
    for (const Way& way : ways) {
      if (options.progress)
        options.progress(static_cast<double>(done++) /
                         static_cast<double>(rigs.size() * ways.size()));
      const StatusOr<WayResult> run = RunWay(
          options, rig_name, static_cast<int>(rig.sensors.size()), way, wave_s);
      if (!run.ok()) {
        // A calibration the solver refused is a result too: the row says
        // so, the note says why, the other ways still run.
        t.rows.push_back(
            {{"rig", rig_name}, {"way", way.name}, {"world", "failed"}});
        t.notes.push_back(fmt::format("{}, {}: {}", rig_name, way.name,
                                      run.status().message()));
        continue;
      }
      const WayResult& r = *run;
      nlohmann::json row = {{"rig", rig_name},
                            {"way", way.name},
                            {"world", WorldFrameName(r.world_frame)},
                            {"worst_mm", r.worst_mm},
                            {"worst_deg", r.worst_deg},
                            {"frame_tilt_deg", r.frame_tilt_deg},
                            {"frame_origin_m", r.frame_origin_m},
                            {"positions", r.mean_positions},
                            {"server_cores", r.server_cores},
                            {"finder_ms", r.finder_ms_per_frame},
                            {"finder_dropped", r.finder_dropped}};
      for (size_t k = 0; k < std::size(kLateness); ++k) {
        const std::string key = kLateness[k].key;
        row[key + "_p99_ms"] = r.lateness[k].p99_ms;
        row[key + "_max_ms"] = r.lateness[k].max_ms;
      }
      t.rows.push_back(row);
    }
  }
  t.notes.push_back(
      "Every way runs the same scene (seed, motion: a person walking in the "
      "room) with the simulated clients in this process; the wand is waved "
      "for --seconds (default 20) after the clocks settle, without "
      "extension.");
  t.notes.push_back(
      "Pose errors are in the floor marks' frame; where the marks were "
      "missed or never set (the rows 'no floor marks'), relative to the "
      "first sensor. frame tilt and origin: the world frame against the "
      "truth (the floor marks', or the fallback's: floor-plane, the floor "
      "in the depth images).");
  t.notes.push_back(
      "server cores: CPU seconds a second of the server's io thread and its "
      "wand finder's thread while the wand is waved (the clients' rendering "
      "and detection are theirs, not counted).");
  t.notes.push_back(
      "io wait: how late a timer due every millisecond on the server's io "
      "thread runs while the wand is waved: how long a body frame arriving "
      "then waits before the server reads it (on a 2-core machine shared "
      "with the clients, preemption included). io/depth: the io thread's "
      "time on one depth frame or one of the finder's results.");
  t.notes.push_back(
      "body late: a body frame's capture to its arrival at the server, "
      "over the whole session; here mostly the simulated clients' own "
      "rendering on the shared cores, not the server.");
  t.notes.push_back(
      "Targets: every sensor within 5 mm and 0.3 deg; with depth at 5 Hz "
      "from 4 sensors at most one core, and no body frame delayed by more "
      "than 5 ms by it; the world frame within 0.5 deg and 5 cm (floor "
      "marks) or 1.5 deg and 20 cm (a fallback).");
  return t;
}

}  // namespace trimo
