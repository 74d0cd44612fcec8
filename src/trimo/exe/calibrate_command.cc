#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "trimo/calib/calibration.h"
#include "trimo/calib/calibration_file.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/exe/commands.h"
#include "trimo/formats/recording.h"
#include "trimo/net/token.h"
#include "trimo/protocol/convert.h"
#include "trimo/server/calibration_session.h"
#include "trimo/server/capture_server.h"
#include "trimo/server/offline_calibration.h"
#include "trimo/util/console.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

void Print(const Calibration& c, const std::map<uint32_t, Rigid3>& truth,
           const std::string& out, bool json) {
  // A calibration whose world frame is its own (a person's, a sensor's)
  // is compared with the truth after the rigid transform that best puts
  // the sensors onto the true ones; one from floor marks or still
  // positions as it is.
  const bool realigned = c.world_frame == WorldFrame::kPerson ||
                         c.world_frame == WorldFrame::kFloorPlane ||
                         c.world_frame == WorldFrame::kReferenceSensor;
  const WorldFrameError frame_error =
      truth.empty() ? WorldFrameError{} : MeasureWorldFrame(c, truth);
  const Rigid3 aligned =
      realigned ? frame_error.truth_from_calibrated : Rigid3();
  if (json) {
    nlohmann::json j = {
        {"method", CalibrationMethodName(c.method)},
        {"world_frame", WorldFrameName(c.world_frame)},
        {"world_frame_description", c.world_frame_description},
        {"floor_marks_found", c.world_frame == WorldFrame::kFloorMarks},
        {"solver", c.solver_report},
        {"residual_rms_m", c.residual_rms_m},
        {"out", out},
        {"sensors", nlohmann::json::array()}};
    if (!truth.empty()) {
      j["world_frame_tilt_deg"] = frame_error.tilt_deg;
      j["world_frame_origin_m"] = frame_error.origin_m;
    }
    for (const SensorCalibration& s : c.sensors) {
      nlohmann::json js = {{"sensor_id", s.sensor_id},
                           {"residual_rms_m", s.residual_rms_m},
                           {"observations", s.observations},
                           {"matched", s.matched},
                           {"outliers", s.outliers}};
      if (s.position_uncertainty_m && s.rotation_uncertainty_deg) {
        js["position_uncertainty_m"] = *s.position_uncertainty_m;
        js["rotation_uncertainty_deg"] = *s.rotation_uncertainty_deg;
      }
      auto t = truth.find(s.sensor_id);
      if (t != truth.end()) {
        const Rigid3 pose = aligned * s.world_from_sensor;
        js["position_error_m"] =
            (pose.translation - t->second.translation).norm();
        js["rotation_error_deg"] =
            RotationAngleBetween(pose, t->second) * 180 / M_PI;
      }
      j["sensors"].push_back(js);
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  fmt::print("calibration ({}): {}\n", CalibrationMethodName(c.method),
             c.world_frame_description);
  fmt::print("  solver: {}\n", c.solver_report);
  if (!truth.empty()) {
    fmt::print(
        "  world frame against the simulator's truth: up {:.2f} deg off, "
        "origin {:.0f} mm off\n",
        frame_error.tilt_deg, frame_error.origin_m * 1000);
  }
  for (const SensorCalibration& s : c.sensors) {
    std::string truth_part;
    auto t = truth.find(s.sensor_id);
    if (t != truth.end()) {
      const Rigid3 pose = aligned * s.world_from_sensor;
      truth_part = fmt::format(
          "; against the simulator's truth{} {:.1f} mm, {:.2f} deg",
          realigned ? " (its own world frame put onto the true one)" : "",
          (pose.translation - t->second.translation).norm() * 1000,
          RotationAngleBetween(pose, t->second) * 180 / M_PI);
    }
    std::string uncertainty;
    if (s.position_uncertainty_m && s.rotation_uncertainty_deg) {
      // Relative to the solve's reference sensor, whose own is zero.
      uncertainty =
          *s.position_uncertainty_m > 0
              ? fmt::format(", +-{:.0f} mm and +-{:.2f} deg from the data",
                            *s.position_uncertainty_m * 1000,
                            *s.rotation_uncertainty_deg)
              : ", the reference the others' uncertainty is relative to";
    }
    fmt::print("  sensor {}: residual {:.1f} mm, {} observations{}{}\n",
               s.sensor_id, s.residual_rms_m * 1000, s.observations,
               uncertainty, truth_part);
  }
  fmt::print("written to {}\n", out);
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Find every sensor's pose (docs/calibration.md). Offline: `trimo "
      "calibrate REC --method wand|two-position|skeleton --out FILE` from a "
      "recording's wand observations or body frames. Live: `trimo calibrate "
      "--port P --token-file F --clients N --seconds S --out FILE` waits for N "
      "clients, has them look for the wand for S seconds (longer while the "
      "positions cannot place every sensor, up to --max-seconds) and "
      "solves.");
  struct Options {
    std::string recording, out = "calibration.json";
    CalibrationMethod method = CalibrationMethod::kWand;
    CaptureServerOptions server;
    int clients = 1;
    double seconds = 25;
    std::optional<double> max_seconds;
    bool json = false;
    bool quiet = false;
    bool strict = false;
    std::optional<std::string> token, token_file;
  };
  auto o = std::make_shared<Options>();
  o->server.port = 0;
  cmd->add_option("recording", o->recording,
                  "Recording to calibrate from (offline)");
  cmd->add_option("--method", o->method,
                  "wand (trimo's, moving wand), two-position (the thesis's) "
                  "or skeleton (from people; default wand)")
      ->transform(
          CLI::CheckedTransformer(std::map<std::string, CalibrationMethod>{
              {"wand", CalibrationMethod::kWand},
              {"two-position", CalibrationMethod::kTwoPosition},
              {"skeleton", CalibrationMethod::kSkeleton}}));
  cmd->add_option("--out", o->out,
                  "Calibration file to write (default calibration.json)");
  cmd->add_option("--port", o->server.port, "Live: TCP port to listen on");
  cmd->add_option("--bind", o->server.bind_address,
                  "Live: address to listen on (default 0.0.0.0)");
  AddTokenOptions(cmd, &o->token, &o->token_file, "Live: the clients' token");
  cmd->add_option("--clients", o->clients,
                  "Live: sensors to wait for (default 1)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--seconds", o->seconds,
                  "Live: how long the wand is waved at least (default 25)")
      ->check(CLI::Range(3.0, 3600.0));
  cmd->add_option("--max-seconds", o->max_seconds,
                  "Live: past --seconds, the waving goes on while the wand "
                  "positions do not place every sensor, up to this long "
                  "(default 3 x --seconds; --seconds for no extension)")
      ->check(CLI::Range(3.0, 10800.0));
  AddWandDetectionOptions(cmd, &o->server.wand_detection,
                          &o->server.depth_rate_hz);
  cmd->add_flag("--require-floor-marks", o->server.require_floor_marks,
                "Fail (nothing written) rather than fall back to the floor "
                "in the depth images or the people in view when the wand's "
                "floor marks are not found (without it such a calibration "
                "is written and the exit status is 3)");
  cmd->add_flag("--json", o->json, "Print the result as JSON on stdout");
  cmd->add_flag("--strict", o->strict,
                "With a recording: refuse a damaged one (exit 2) instead of "
                "using what comes before the damage with a warning");
  cmd->add_flag("--quiet", o->quiet,
                "Live: no progress on stdout and only warnings in the log; "
                "the result is still printed");
  cmd->callback([o]() {
    auto fail = [](const Status& s) { ExitWithError("calibrate", s); };
    if (!o->recording.empty()) {
      const RecordingContents rec =
          ReadRecordingOrExit("calibrate", o->recording, o->strict);
      auto c = CalibrateRecordingOffline(rec, o->recording, o->method,
                                         o->server.require_floor_marks);
      if (!c.ok()) fail(c.status());
      const Status w = WriteCalibrationFile(c->calibration, o->out);
      if (!w.ok()) fail(w);
      Print(c->calibration, c->truth, o->out, o->json);
      std::exit(ExitCodeForWorldFrame(c->calibration));
    }
    auto token = ResolveToken(o->token, o->token_file);
    if (!token.ok())
      fail(InvalidArgumentError(
          "give a recording, or to calibrate live a token (--token-file, "
          "TRIMO_TOKEN or --token) and --port: " +
          token.status().message()));
    o->server.token = *token;
    if (o->method != CalibrationMethod::kWand)
      fail(InvalidArgumentError("live calibration uses --method wand"));
    const double max_wave_s = o->max_seconds.value_or(3 * o->seconds);
    if (max_wave_s < o->seconds)
      fail(InvalidArgumentError(
          fmt::format("--max-seconds {:.0f} is shorter than --seconds {:.0f}",
                      max_wave_s, o->seconds)));
    // Progress on stdout, redrawn in place on a terminal (a line a second
    // in a file); the server's log on stderr says what is not progress.
    Console console(o->json || o->quiet);
    if (o->quiet) spdlog::set_level(spdlog::level::warn);
    boost::asio::io_context io;
    o->server.fuse = false;
    o->server.calibration_out = o->out;
    CaptureServer server(io, o->server);
    const Status s = server.Start();
    if (!s.ok()) fail(s);
    // Where to connect, for people and scripts alike (as `trimo server`).
    std::cerr << fmt::format("trimo calibrate: listening on {}:{}\n",
                             o->server.bind_address, server.port())
              << std::flush;
    CalibrationSessionOptions co;
    co.sensors = o->clients;
    // The clients' clocks converge first: a wand position is only used
    // once its sensor's clock is known, and the room's depth for the
    // server's own wand finding is taken in the first second.
    co.settle_s = 2;
    co.wave_s = o->seconds;
    co.max_wave_s = max_wave_s;
    co.fuse_after = false;
    using Kind = CalibrationSession::Event::Kind;
    CalibrationSession session(
        io, server, co, [&](const CalibrationSession::Event& e) {
          switch (e.kind) {
            case Kind::kWaiting:
              console.Update(fmt::format("  {} of {} sensors connected",
                                         e.connected, o->clients));
              break;
            case Kind::kSettling:
              break;
            case Kind::kStarted:
              console.Step(
                  fmt::format("waving the wand for {:.0f} s", o->seconds));
              break;
            case Kind::kProgress:
            case Kind::kExtended: {
              std::string line = fmt::format("  {:3.0f} s", e.elapsed_s);
              for (const auto& [id, p] : e.progress)
                line += fmt::format(
                    "  sensor {}: {} positions, {:.0f} % of its view", id,
                    p.wand_positions, 100 * p.view_coverage);
              if (!e.why_extended.empty())
                console.Step(fmt::format("waving on (up to {:.0f} s): {}",
                                         co.max_wave_s, e.why_extended));
              console.Update(line);
              break;
            }
            case Kind::kSolving:
              console.EndUpdates();
              console.Step("solving");
              break;
            case Kind::kSolved:
            case Kind::kFailed:
              console.EndUpdates();
              server.Stop();
              boost::asio::post(io, [&]() { io.stop(); });
              break;
          }
        });
    session.Start();
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](boost::system::error_code ec, int) {
      if (ec) return;
      session.Cancel();
      server.Stop();
      boost::asio::post(io, [&]() { io.stop(); });
    });
    io.run();
    console.EndUpdates();
    const auto& result = session.result();
    if (!result) fail(UnavailableError("stopped before calibrating"));
    if (!result->ok()) fail(result->status());
    Print(**result, session.simulated_poses(), o->out, o->json);
    std::exit(ExitCodeForWorldFrame(**result));
  });
}

}  // namespace trimo
