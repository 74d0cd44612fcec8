// `trimo demo`: a whole simulated session, every part of trimo in turn:
// the server and four client processes over TCP on loopback, clock sync,
// wand calibration from rendered depth frames, live fusion, the viewer,
// the recording, the exports and the accuracy against the ground truth.

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string_view>

#include "trimo/calib/world_frame_error.h"
#include "trimo/exe/commands.h"
#include "trimo/formats/export.h"
#include "trimo/protocol/convert.h"
#include "trimo/server/calibration_session.h"
#include "trimo/server/capture_server.h"
#include "trimo/server/server_report.h"
#include "trimo/sim/scenario.h"
#include "trimo/util/console.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/exec_args.h"
#include "trimo/util/quantile.h"
#include "trimo/util/time.h"
#include "trimo/viz/viewer_server.h"

namespace trimo {
namespace {

struct DemoOptions {
  double seconds = 20;
  double calibration_seconds = 20;
  bool require_floor_marks = false;
  bool viewer = true;
  uint16_t viewer_port = 8080;
  std::string out = "out/demo";
  std::string motion;  // default: the CMU walk in data/
  std::string rig = "thesis4";
  uint64_t seed = 1;
  bool json = false;
  bool quiet = false;
  bool triggered = false;  // the sensors capture together (a reference)
  bool align = true;       // the live fusion's time alignment
  // Who finds the wand (server: the clients send depth frames, as
  // bridges from vendors' SDKs do).
  WandDetectionSite wand_detection = WandDetectionSite::kAuto;
  double depth_rate_hz = 10;
};

// Wand positions each sensor should have before the demo solves.
constexpr int kEnoughWandPositions = 120;

// Runs this executable with `args`, its output to `log`, and the session
// token in its environment (TRIMO_TOKEN), where other users cannot read it.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log,
            const std::string& token) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> arg_strings = args;
  std::vector<std::string> env_strings = EnvironmentWith("TRIMO_TOKEN", token);
  const std::vector<char*> argv = ExecArray(arg_strings);
  const std::vector<char*> env = ExecArray(env_strings);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr,
                             argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits up to `seconds` for every child, then kills what is left.
void Reap(std::vector<pid_t>& pids, double seconds) {
  const int64_t until = SteadyNowNanos() + SecondsToNanos(seconds);
  while (!pids.empty()) {
    std::erase_if(pids, [](pid_t p) {
      int status = 0;
      return waitpid(p, &status, WNOHANG) == p;
    });
    if (pids.empty() || SteadyNowNanos() > until) break;
    usleep(50'000);
  }
  for (pid_t p : pids) {
    kill(p, SIGKILL);
    int status = 0;
    waitpid(p, &status, 0);
  }
  pids.clear();
}

int RunDemo(const DemoOptions& o) {
  const std::filesystem::path out = o.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "trimo demo: cannot create " << out << ": "
              << PrintableText(ec.message()) << "\n";
    return kExitFailed;
  }
  const std::string motion = o.motion.empty()
                                 ? (DataDir() / "mocap/cmu/35_01.amc").string()
                                 : o.motion;
  Scenario scenario;
  scenario.rig = o.rig;
  scenario.seed = o.seed;
  scenario.people = {PersonScenario{motion}};
  auto scene = BuildScene(scenario);
  auto rig = LoadRig(o.rig);
  if (!scene.ok() || !rig.ok()) {
    std::cerr << "trimo demo: "
              << (scene.ok() ? rig.status() : scene.status()).message() << "\n";
    return kExitBadInput;
  }
  // Steps and progress on stdout, once: the log (stderr) keeps to what is
  // not progress. --json and --quiet leave stdout to the summary.
  Console console(o.json || o.quiet);
  if (o.quiet) spdlog::set_level(spdlog::level::warn);
  const auto say = [&](const std::string& line) { console.Step(line); };

  boost::asio::io_context io;
  CaptureServerOptions so;
  so.bind_address = "127.0.0.1";
  so.port = 0;
  // A token of this session only, which its clients get from their
  // environment.
  std::random_device random;
  so.token = fmt::format("trimo-demo-{:08x}{:08x}", random(), random());
  so.record_path = (out / "session.trec").string();
  so.overwrite = true;
  so.calibration_out = (out / "calibration.json").string();
  so.require_floor_marks = o.require_floor_marks;
  so.fuse = false;  // until calibrated
  so.pipeline.align = o.align;
  so.wand_detection = o.wand_detection;
  so.depth_rate_hz = o.depth_rate_hz;
  CaptureServer server(io, so);
  if (Status s = server.Start(); !s.ok()) {
    std::cerr << "trimo demo: " << PrintableText(s.message()) << "\n";
    return kExitFailed;
  }
  std::unique_ptr<ViewerServer> viewer;
  if (o.viewer) {
    viewer = std::make_unique<ViewerServer>(io, server);
    if (Status s = viewer->Start("127.0.0.1", o.viewer_port); !s.ok()) {
      std::cerr << "trimo demo: viewer: " << PrintableText(s.message())
                << " (use --viewer-port or --no-viewer)\n";
      return kExitFailed;
    }
    say(fmt::format("viewer: http://127.0.0.1:{}/", viewer->port()));
  }
  say(fmt::format("server on 127.0.0.1:{}, recording to {}", server.port(),
                  so.record_path));

  // The clients: one process per sensor of the rig.
  std::vector<pid_t> children;
  const double client_seconds = o.calibration_seconds + o.seconds + 30;
  for (size_t i = 0; i < rig->sensors.size(); ++i) {
    std::vector<std::string> args = {
        "trimo",     "client",
        "--server",  fmt::format("127.0.0.1:{}", server.port()),
        "--source",  "sim",
        "--rig",     o.rig,
        "--sensor",  std::to_string(i),
        "--motion",  motion,
        "--seed",    std::to_string(o.seed),
        "--seconds", fmt::format("{:.0f}", client_seconds)};
    if (o.triggered) args.push_back("--triggered");
    const pid_t pid = Spawn(
        args, (out / fmt::format("client-{}.log", i + 1)).string(), so.token);
    if (pid < 0) {
      std::cerr << "trimo demo: cannot start client " << i + 1 << "\n";
      Reap(children, 0);
      return kExitFailed;
    }
    children.push_back(pid);
  }
  say(fmt::format("started {} client processes", children.size()));

  // Ground truth of the capture, for the accuracy.
  struct Sample {
    double t_s;
    JointArray<std::optional<Eigen::Vector3d>> joints;
    double side_confidence = 0.5;
    uint32_t side_switches = 0;
  };
  std::vector<Sample> fused;
  // Calibration comes first (CalibrationSession); then the capture.
  bool capturing = false;
  int64_t capture_start = 0;
  std::optional<StatusOr<Calibration>> calibration;
  std::string failure;
  server.OnFused([&](const wire::FusedFrame& f) {
    if (!capturing || f.people().empty()) return;
    // The person seen by most sensors.
    const wire::FusedPersonMsg* best = &f.people(0);
    for (const auto& p : f.people())
      if (p.sensors() > best->sensors()) best = &p;
    Sample s;
    s.t_s = NanosToSeconds(f.t_server_ns() - server.session_start_ns());
    for (int j = 0; j < std::min(kJointCount, best->joints_size()); ++j)
      if (best->joints(j).valid())
        s.joints[j] = ToEigen(best->joints(j).position());
    s.side_confidence = best->side_confidence();
    s.side_switches = best->side_switches();
    fused.push_back(s);
  });

  boost::asio::steady_timer tick(io);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  std::function<void()> session_cancel = [] {};
  auto finish = [&](const std::string& why) {
    if (!why.empty()) failure = why;
    console.EndUpdates();
    capturing = false;
    server.Stop();
    if (viewer) viewer->Stop();
    boost::system::error_code ignored;
    signals.cancel(ignored);
    tick.cancel();
    session_cancel();
    boost::asio::post(io, [&]() { io.stop(); });
  };
  signals.async_wait([&](boost::system::error_code wait_ec, int) {
    if (!wait_ec) finish("interrupted");
  });
  // Wand calibration: the clients' clocks settle for 2 s once all are
  // connected; waved for the given time, kept going (up to three times as
  // long) while a sensor still has too few wand positions or the positions
  // do not yet place every sensor, as a user is told to keep waving.
  CalibrationSessionOptions co;
  co.sensors = static_cast<int>(children.size());
  co.settle_s = 2;
  co.wave_s = o.calibration_seconds;
  co.max_wave_s = 3 * o.calibration_seconds;
  co.enough_positions = kEnoughWandPositions;
  co.connect_timeout_s = 30;
  co.progress_every_s = 5;
  using Kind = CalibrationSession::Event::Kind;
  int last_report = -1;
  std::function<void()> capture_step;
  CalibrationSession session(
      io, server, co, [&](const CalibrationSession::Event& e) {
        std::string line;
        for (const auto& [id, p] : e.progress)
          line += fmt::format("  sensor {}: {} ({:.0f} %)", id,
                              p.wand_positions, 100 * p.view_coverage);
        switch (e.kind) {
          case Kind::kWaiting:
            break;
          case Kind::kSettling:
            say(fmt::format("{} sensors connected; syncing clocks",
                            e.connected));
            break;
          case Kind::kStarted:
            say(fmt::format(
                "calibrating: the wand is set on the floor marks, then waved "
                "for {:.0f} s (up to {:.0f} s while the wand positions cannot "
                "place every sensor)",
                o.calibration_seconds, 3 * o.calibration_seconds));
            break;
          case Kind::kProgress:
          case Kind::kExtended:
            console.Update(
                fmt::format("  {:4.0f} s wand positions (view covered):{}",
                            e.elapsed_s, line));
            if (!e.why_extended.empty())
              say(fmt::format("  waving on: {}", e.why_extended));
            break;
          case Kind::kSolving:
            console.EndUpdates();
            break;
          case Kind::kFailed:
            finish(e.connected < co.sensors
                       ? fmt::format("{} (see {}/client-*.log)",
                                     e.result->status().message(), o.out)
                       : "calibration failed: " + e.result->status().message());
            break;
          case Kind::kSolved:
            calibration = *e.result;
            say(fmt::format("calibrated: residual {:.1f} mm RMS ({})",
                            (*e.result)->residual_rms_m * 1000,
                            so.calibration_out));
            capturing = true;
            capture_start = SteadyNowNanos();
            say(fmt::format("capturing for {:.0f} s", o.seconds));
            capture_step();
            break;
        }
      });
  session_cancel = [&]() { session.Cancel(); };
  capture_step = [&]() {
    if (!capturing) return;
    const double in_phase = NanosToSeconds(SteadyNowNanos() - capture_start);
    const int report = static_cast<int>(in_phase / 5);
    if (report != last_report) {
      last_report = report;
      console.Update(
          fmt::format("  {:4.0f} s {} fused frames", in_phase, fused.size()));
    }
    if (in_phase > o.seconds) {
      finish("");
      return;
    }
    tick.expires_after(std::chrono::milliseconds(100));
    tick.async_wait([&](boost::system::error_code wait_ec) {
      if (!wait_ec) capture_step();
    });
  };
  // Reports and truth poses while the clients are still connected.
  std::map<uint64_t, ClientReport> reports;
  std::map<uint32_t, Rigid3> true_poses;
  server.OnFused([&](const wire::FusedFrame&) {
    if (true_poses.empty()) true_poses = server.SimulatedPoses();
  });
  session.Start();
  io.run();
  reports = server.Reports();
  Reap(children, 5);
  if (!failure.empty()) {
    std::cerr << "trimo demo: " << failure << "\n";
    return kExitFailed;
  }

  // Accuracy against the ground truth.
  JointArray<double> err_sum{};
  JointArray<int> err_n{};
  for (const Sample& s : fused) {
    const JointPositions truth = scene->PoseInWorld(0, s.t_s);
    for (int j = 0; j < kJointCount; ++j) {
      const auto& p = s.joints[j];
      if (!p) continue;
      err_sum[j] += (*p - truth[j]).norm();
      ++err_n[j];
    }
  }
  double all_sum = 0;
  int all_n = 0;
  for (int j = 0; j < kJointCount; ++j) {
    all_sum += err_sum[j];
    all_n += err_n[j];
  }
  // Left and right: the sided joints against the truth as labelled and
  // mirrored; a frame closer to the mirror is a mirrored frame.
  double sided_sum = 0, mirrored_sum = 0, confidence_sum = 0;
  int sided_n = 0, mirrored_frames = 0;
  uint32_t side_switches = 0;
  for (const Sample& s : fused) {
    const JointPositions truth = scene->PoseInWorld(0, s.t_s);
    double as_is = 0, mirrored = 0;
    int n = 0;
    for (int j = 0; j < kJointCount; ++j) {
      const JointType m = MirrorJoint(JointAt(j));
      const auto& p = s.joints[j];
      if (m == JointAt(j) || !p) continue;
      as_is += (*p - truth[j]).norm();
      mirrored += (*p - truth[m]).norm();
      ++n;
    }
    if (n == 0) continue;
    sided_sum += as_is / n;
    mirrored_sum += mirrored / n;
    ++sided_n;
    mirrored_frames += mirrored < as_is ? 1 : 0;
    confidence_sum += s.side_confidence;
    side_switches = std::max(side_switches, s.side_switches);
  }
  std::vector<double> sync_abs;
  for (const auto& [key, r] : reports) {
    // After the first second (the clock filter converging).
    for (size_t i = 30; i < r.sync_errors_s.size(); ++i)
      sync_abs.push_back(std::abs(r.sync_errors_s[i]));
  }

  // Exports.
  nlohmann::json outputs = {{"recording", so.record_path},
                            {"calibration", so.calibration_out}};
  std::string export_problem;
  if (auto rec = ReadRecording(so.record_path); rec.ok()) {
    if (auto frames = FusedFramesOf(*rec); frames.ok()) {
      const auto csv = out / "session.csv";
      const auto json_path = out / "session.json";
      Status s = WriteCsv(*frames, csv);
      if (s.ok()) s = WriteJson(*frames, json_path);
      if (auto track = ResampleTrack(*frames, 30); track.ok() && s.ok()) {
        s = WriteTrc(*track, out / "session.trc");
        if (s.ok()) s = WriteBvh(*track, out / "session.bvh");
      }
      if (s.ok()) {
        outputs["trc"] = (out / "session.trc").string();
        outputs["csv"] = csv.string();
        outputs["json"] = json_path.string();
        outputs["bvh"] = (out / "session.bvh").string();
      } else {
        export_problem = s.message();
      }
    } else {
      export_problem = frames.status().message();
    }
  } else {
    export_problem = rec.status().message();
  }

  nlohmann::json summary;
  summary["sensors"] = nlohmann::json::array();
  const Calibration* calib =
      calibration && calibration->ok() ? &**calibration : nullptr;
  for (const auto& [key, r] : reports) {
    nlohmann::json js = ClientReportJson(r);
    js["clock_drift_ppm"] = r.clock_drift * 1e6;
    {
      std::vector<double> mine;
      for (size_t i = 30; i < r.sync_errors_s.size(); ++i)
        mine.push_back(std::abs(r.sync_errors_s[i]));
      js["sync_p99_ms"] = Quantile(mine, 0.99) * 1000;
    }
    if (calib) {
      if (const SensorCalibration* sc = calib->Find(r.sensor_id)) {
        js["calibration_residual_m"] = sc->residual_rms_m;
        auto t = true_poses.find(r.sensor_id);
        if (t != true_poses.end()) {
          js["pose_error_m"] =
              (sc->world_from_sensor.translation - t->second.translation)
                  .norm();
          js["pose_error_deg"] =
              RotationAngleBetween(sc->world_from_sensor, t->second) * 180 /
              M_PI;
        }
      }
    }
    summary["sensors"].push_back(js);
  }
  summary["sync_p99_ms"] = Quantile(sync_abs, 0.99) * 1000;
  summary["sync_p50_ms"] = Quantile(sync_abs, 0.5) * 1000;
  summary["calibration_rms_m"] = calib ? calib->residual_rms_m : 0;
  if (calib) {
    summary["calibration_world_frame"] = calib->world_frame_description;
    summary["floor_marks_found"] =
        calib->world_frame == WorldFrame::kFloorMarks;
    summary["world_frame"] = WorldFrameName(calib->world_frame);
    if (!true_poses.empty()) {
      const WorldFrameError e = MeasureWorldFrame(*calib, true_poses);
      summary["world_frame_tilt_deg"] = e.tilt_deg;
      summary["world_frame_origin_m"] = e.origin_m;
    }
  }
  summary["fused_frames"] = fused.size();
  summary["mean_mae_m"] = all_n ? all_sum / all_n : 0;
  summary["left_right"] = {
      {"mae_m", sided_n ? sided_sum / sided_n : 0},
      {"mirrored_mae_m", sided_n ? mirrored_sum / sided_n : 0},
      {"mirrored_share",
       sided_n ? static_cast<double>(mirrored_frames) / sided_n : 0},
      {"mean_confidence", sided_n ? confidence_sum / sided_n : 0},
      {"switches", side_switches}};
  summary["joints"] = nlohmann::json::object();
  for (int j = 0; j < kJointCount; ++j) {
    const size_t k = static_cast<size_t>(j);
    summary["joints"][std::string(JointName(JointAt(j)))] = {
        {"mae_m", err_n[k] ? err_sum[k] / err_n[k] : 0}, {"frames", err_n[k]}};
  }
  summary["latency_p99_ms"] = {
      {"arrival_to_handoff",
       server.latency().arrival_to_handoff_s.Quantile(0.99) * 1000},
      {"arrival_to_fused",
       server.latency().arrival_to_fused_s.Quantile(0.99) * 1000},
      {"capture_to_fused",
       server.latency().capture_to_fused_s.Quantile(0.99) * 1000}};
  summary["outputs"] = outputs;
  if (!export_problem.empty()) summary["export_problem"] = export_problem;

  if (o.json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    fmt::print("\nsummary\n");
    fmt::print("  sensors: {}\n", reports.size());
    for (const auto& js : summary["sensors"]) {
      fmt::print(
          "    sensor {}: {} frames, {} dropped, clock offset {:+.3f} s, "
          "residual {:.1f} mm, pose error {:.1f} mm {:.2f} deg\n",
          js["sensor_id"].get<uint32_t>(), js["body_frames"].get<uint64_t>(),
          js["dropped_frames"].get<uint64_t>(),
          js["clock_offset_s"].get<double>(),
          js.value("calibration_residual_m", 0.0) * 1000,
          js.value("pose_error_m", 0.0) * 1000,
          js.value("pose_error_deg", 0.0));
    }
    fmt::print("  clock sync error: p50 {:.3f} ms, p99 {:.3f} ms\n",
               summary["sync_p50_ms"].get<double>(),
               summary["sync_p99_ms"].get<double>());
    const auto& lr = summary["left_right"];
    fmt::print(
        "  left/right: {:.0f} % of frames mirrored (sided joints {:.1f} cm "
        "as labelled, {:.1f} cm mirrored), {} switches, confidence {:.2f}\n",
        100 * lr["mirrored_share"].get<double>(),
        100 * lr["mae_m"].get<double>(),
        100 * lr["mirrored_mae_m"].get<double>(),
        lr["switches"].get<uint32_t>(), lr["mean_confidence"].get<double>());
    fmt::print("  calibration residual: {:.1f} mm RMS\n",
               summary["calibration_rms_m"].get<double>() * 1000);
    if (calib) {
      fmt::print("  world frame: {}", calib->world_frame_description);
      if (summary.contains("world_frame_tilt_deg")) {
        fmt::print(
            " (against the simulator's truth: up {:.2f} deg off, "
            "origin {:.0f} mm off)",
            summary["world_frame_tilt_deg"].get<double>(),
            summary["world_frame_origin_m"].get<double>() * 1000);
      }
      fmt::print("\n");
    }
    fmt::print(
        "  latency p99: arrival to fusion {:.2f} ms, arrival to fused "
        "{:.2f} ms, capture to fused {:.2f} ms\n",
        summary["latency_p99_ms"]["arrival_to_handoff"].get<double>(),
        summary["latency_p99_ms"]["arrival_to_fused"].get<double>(),
        summary["latency_p99_ms"]["capture_to_fused"].get<double>());
    fmt::print("  fused MAE against ground truth: {:.2f} cm over {} frames\n",
               summary["mean_mae_m"].get<double>() * 100, fused.size());
    for (int j = 0; j < kJointCount; ++j) {
      const size_t k = static_cast<size_t>(j);
      fmt::print("    {:<14} {:6.2f} cm\n", JointName(JointAt(j)),
                 err_n[k] ? 100 * err_sum[k] / err_n[k] : 0.0);
    }
    fmt::print("  files:\n");
    for (const auto& [k, v] : outputs.items())
      fmt::print("    {:<12} {}\n", k, v.get<std::string>());
    if (!export_problem.empty()) fmt::print("  export: {}\n", export_problem);
  }
  if (fused.empty()) return kExitFailed;
  return calib ? ExitCodeForWorldFrame(*calib) : kExitOk;
}

}  // namespace

void RegisterDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "A whole simulated session: the server and one client process per "
      "sensor (thesis4: four) over TCP on loopback, clock sync, wand "
      "calibration from rendered depth frames, live fusion of a CMU walk, "
      "the live viewer, the recording, TRC/CSV/JSON/BVH exports and the "
      "accuracy against the ground truth. About a minute.");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--seconds", o->seconds, "Capture length (default 20)")
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_option("--calibration-seconds", o->calibration_seconds,
                  "How long the wand is shown and waved (default 20)")
      ->check(CLI::Range(10.0, 600.0));
  cmd->add_flag("--require-floor-marks", o->require_floor_marks,
                "Stop rather than capture in a fallback frame (the floor in "
                "the depth images, the people in view) when the calibration "
                "does not find the floor marks (without it the demo goes on "
                "and its exit status is 3)");
  cmd->add_flag("!--no-viewer", o->viewer, "Do not serve the live viewer");
  cmd->add_option("--viewer-port", o->viewer_port,
                  "Port of the viewer (default 8080; 0: any free one)");
  cmd->add_option("--out", o->out,
                  "Folder for the recording, calibration and exports "
                  "(default out/demo)");
  cmd->add_option("--motion", o->motion,
                  "Motion: a parametric one, or a .bvh, .amc or .c3d file "
                  "(default: the CMU walk data/mocap/cmu/35_01.amc)");
  cmd->add_option("--rig", o->rig, "Sensor layout (default thesis4)");
  cmd->add_option("--seed", o->seed, "Scene seed (default 1)");
  cmd->add_flag("--json", o->json,
                "Print the summary as one JSON object on stdout");
  cmd->add_flag("--triggered", o->triggered,
                "The simulated sensors capture at the same instants (as if "
                "triggered together): the reference for the live fusion's "
                "time alignment");
  cmd->add_flag("!--no-align", o->align,
                "Fuse each sensor's newest frame as captured, not brought to "
                "the fused instant (the thesis's way)");
  AddWandDetectionOptions(cmd, &o->wand_detection, &o->depth_rate_hz);
  cmd->add_flag("--quiet", o->quiet,
                "No progress, and only warnings and errors in the log: "
                "the summary alone");
  cmd->callback([o]() { std::exit(RunDemo(*o)); });
}

}  // namespace trimo
