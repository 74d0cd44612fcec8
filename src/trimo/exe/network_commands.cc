#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "trimo/calib/calibration_file.h"
#include "trimo/client/sources.h"
#include "trimo/exe/commands.h"
#include "trimo/net/token.h"
#include "trimo/server/calibration_session.h"
#include "trimo/server/capture_server.h"
#include "trimo/server/server_report.h"
#include "trimo/util/time.h"
#include "trimo/viz/osc_stream.h"
#include "trimo/viz/viewer_server.h"

namespace trimo {

void RegisterServerCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "server",
      "Run the capture server: accept clients, check their handshakes "
      "(protocol version, token), keep every client's clock in step, "
      "exchange heartbeats, fuse body frames live with each sensor's "
      "pose (--calibration, a wand calibration first with "
      "--calibrate-seconds, or a simulated sensor's truth), serve the "
      "live viewer (--viewer-port), stream over OSC (--osc) and record "
      "everything (--record). Prints 'listening on ADDRESS:PORT' when "
      "ready; SIGINT or SIGTERM (or --seconds) ends it cleanly, the "
      "recording closed.");
  struct Options {
    CaptureServerOptions server;
    double seconds = 0;
    bool json = false;
    std::string calibration;
    int viewer_port = -1;
    std::string osc;
    double calibrate_seconds = 0;
    int calibrate_clients = 1;
    bool no_align = false, no_angles = false;
    std::optional<std::string> token, token_file;
    std::string viewer_bind = "127.0.0.1";
    std::string viewer_token;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--port", o->server.port,
                  "TCP port (0: any free one; default 7300)");
  cmd->add_option("--bind", o->server.bind_address,
                  "Address to listen on for clients (default 0.0.0.0)");
  AddTokenOptions(cmd, &o->token, &o->token_file,
                  "The shared token clients must present");
  cmd->add_option("--record", o->server.record_path,
                  "Recording to write (default: none)");
  cmd->add_flag("--overwrite", o->server.overwrite,
                "Replace the recording if it exists");
  cmd->add_option("--seconds", o->seconds,
                  "Stop after this long (default: run until a signal)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--json", o->json,
                "At the end, print a JSON report of the clients on stdout");
  cmd->add_option("--calibration", o->calibration,
                  "Calibration file with the sensors' poses (default: none; "
                  "simulated sensors use their true pose until calibrated)");
  cmd->add_option("--calibrate-seconds", o->calibrate_seconds,
                  "Calibrate with the wand first, for this long, once "
                  "--calibrate-clients sensors are connected")
      ->check(CLI::Range(3.0, 3600.0));
  cmd->add_option("--calibrate-clients", o->calibrate_clients,
                  "Sensors to wait for before calibrating (default 1)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--calibration-out", o->server.calibration_out,
                  "Where a new calibration is written (default "
                  "calibration.json when calibrating)");
  cmd->add_flag("--require-floor-marks", o->server.require_floor_marks,
                "With --calibrate-seconds: stop rather than fall back to the "
                "floor in the depth images or the people in view when the "
                "wand's floor marks are not found (without it the server "
                "goes on and its exit status is 3)");
  cmd->add_option("--viewer-port", o->viewer_port,
                  "Serve the live viewer on this port (0: any free one; "
                  "default: no viewer); prints 'viewer on http://...'")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--viewer-bind", o->viewer_bind,
                  "Address the viewer listens on (default 127.0.0.1: this "
                  "machine only; 0.0.0.0 for every network, best with "
                  "--viewer-token)");
  cmd->add_option("--viewer-token", o->viewer_token,
                  "The viewer asks for this token: open "
                  "http://HOST:PORT/?token=TOKEN (default: none)");
  cmd->add_option("--rate", o->server.pipeline.rate_hz,
                  "Fused frames per second, at instants k/RATE of server "
                  "time (0: one at each arriving frame's capture instant; "
                  "default 30)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--no-align", o->no_align,
                "Fuse each sensor's newest frame as captured instead of "
                "bringing every view to the fused instant by its motion "
                "(the thesis's way)");
  cmd->add_option("--osc", o->osc,
                  "Stream fused skeletons as OSC to HOST:PORT (UDP, 30 Hz; "
                  "addresses in docs/protocol.md)");
  AddWandDetectionOptions(cmd, &o->server.wand_detection,
                          &o->server.depth_rate_hz);
  cmd->add_option("--max-frame-rate", o->server.max_body_rate_hz,
                  "Body frames a second one sensor may send, with 10 s "
                  "of them as a burst; those beyond are dropped and counted "
                  "(default 120)")
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_flag("--no-angles", o->no_angles,
                "Do not compute the fused people's joint angles (inverse "
                "kinematics, about 0.6 ms of a core per person and frame)");
  cmd->callback([o]() {
    auto token = ResolveToken(o->token, o->token_file);
    if (!token.ok()) ExitWithError("server", token.status());
    o->server.token = *token;
    o->server.angles = !o->no_angles;
    if (!o->calibration.empty())
      o->server.calibration = ReadCalibrationOrExit("server", o->calibration);
    o->server.pipeline.align = !o->no_align;
    if (o->calibrate_seconds > 0 && o->server.calibration_out.empty())
      o->server.calibration_out = "calibration.json";
    boost::asio::io_context io;
    CaptureServer server(io, o->server);
    const Status s = server.Start();
    if (!s.ok()) ExitWithError("server", s);
    std::cerr << fmt::format("trimo server: listening on {}:{}\n",
                             o->server.bind_address, server.port())
              << std::flush;
    std::unique_ptr<ViewerServer> viewer;
    if (o->viewer_port >= 0) {
      ViewerOptions vo;
      vo.token = o->viewer_token;
      viewer = std::make_unique<ViewerServer>(io, server, vo);
      const Status vs =
          viewer->Start(o->viewer_bind, static_cast<uint16_t>(o->viewer_port));
      if (!vs.ok()) {
        std::cerr << "trimo server: viewer: " << PrintableText(vs.message())
                  << "\n";
        std::exit(kExitFailed);
      }
      // The address to open: this machine's for a viewer on every
      // network (the log does not know the others').
      std::cerr << fmt::format("trimo server: viewer on http://{}:{}/{}{}\n",
                               o->viewer_bind == "0.0.0.0" ? "127.0.0.1"
                                                           : o->viewer_bind,
                               viewer->port(),
                               o->viewer_token.empty() ? "" : "?token=",
                               o->viewer_token,
                               o->viewer_bind == "0.0.0.0"
                                   ? " (listening on every network)"
                                   : "")
                << std::flush;
    }
    std::unique_ptr<OscStream> osc;
    if (!o->osc.empty()) {
      auto made = OscStream::Create(o->osc);
      if (!made.ok()) {
        std::cerr << "trimo server: " << PrintableText(made.status().message())
                  << "\n";
        std::exit(kExitBadInput);
      }
      osc = std::move(*made);
      server.OnFused([&](const wire::FusedFrame& f) {
        osc->Send(f,
                  NanosToSeconds(f.t_server_ns() - server.session_start_ns()));
      });
    }
    // Wand calibration first, when asked; fusion goes on with the
    // previous poses if it fails, but for --require-floor-marks, which
    // stops the server.
    std::function<void()> stop_server;
    std::optional<Status> refused;
    int world_frame_exit = kExitOk;
    std::optional<Calibration> calibrated;  // this run's live calibration
    CalibrationSessionOptions co;
    co.sensors = o->calibrate_clients;
    co.wave_s = std::max(o->calibrate_seconds, 1.0);
    CalibrationSession calibration(
        io, server, co, [&](const CalibrationSession::Event& e) {
          using Kind = CalibrationSession::Event::Kind;
          if (e.kind == Kind::kStarted) {
            spdlog::info(
                "calibrating: {} sensors look for the wand for {:.0f} s",
                e.connected, o->calibrate_seconds);
          } else if (e.kind == Kind::kFailed) {
            spdlog::error("calibration failed: {}",
                          e.result->status().message());
            if (o->server.require_floor_marks) {
              refused = e.result->status();
              stop_server();
              return;
            }
            server.set_fuse(true);
          } else if (e.kind == Kind::kSolved) {
            const Calibration& c = **e.result;
            spdlog::info("calibrated: {:.1f} mm RMS, written to {}",
                         c.residual_rms_m * 1000, o->server.calibration_out);
            world_frame_exit = ExitCodeForWorldFrame(c);
            calibrated = c;
          }
        });
    if (o->calibrate_seconds > 0) calibration.Start();
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    boost::asio::steady_timer deadline(io);
    auto stop = [&]() {
      server.Stop();
      if (viewer) viewer->Stop();
      calibration.Cancel();
      signals.cancel();
      deadline.cancel();
      // Let the goodbyes go out, then end.
      boost::asio::post(io, [&]() { io.stop(); });
    };
    stop_server = stop;
    signals.async_wait([&](boost::system::error_code ec, int) {
      if (!ec) stop();
    });
    if (o->seconds > 0) {
      deadline.expires_after(
          std::chrono::milliseconds(static_cast<int64_t>(o->seconds * 1000)));
      deadline.async_wait([&](boost::system::error_code ec) {
        if (!ec) stop();
      });
    }
    io.run();
    const auto reports = server.Reports();
    if (o->json) {
      nlohmann::json j = ServerReportJson(server);
      if (calibrated) {
        j["world_frame"] = WorldFrameName(calibrated->world_frame);
        j["world_frame_description"] = calibrated->world_frame_description;
        j["floor_marks_found"] =
            calibrated->world_frame == WorldFrame::kFloorMarks;
      }
      std::cout << j.dump(2) << "\n";
    } else {
      if (calibrated) {
        fmt::print("world frame ({}): {}\n",
                   WorldFrameName(calibrated->world_frame),
                   calibrated->world_frame_description);
      }
      for (const auto& [key, r] : reports) {
        fmt::print(
            "client {} {} sensor {}: {} body frames, clock offset {:+.6f} s, "
            "drift {:+.1f} ppm; {}\n",
            key, r.peer, r.sensor_id, r.body_frames, r.clock_offset_s,
            r.clock_drift * 1e6,
            r.closed_because.empty() ? "connected" : r.closed_because);
      }
    }
    if (refused) std::exit(ExitCodeFor(refused->code()));
    std::exit(world_frame_exit);
  });
}

void RegisterClientCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "client",
      "Run a sensor client: connect to a trimo server, handshake, answer its "
      "clock sync, send heartbeats and stream body frames; reconnect with "
      "backoff when the connection is lost. Sources: 'sim', one virtual "
      "Kinect of a simulated scene (every client given the same rig, motion "
      "and seed sees the same people; when the server calibrates it finds the "
      "wand, or sends its depth frames for the server to search); 'replay', "
      "one sensor of a recording; 'ntu', an NTU RGB+D "
      ".skeleton file; 'stdin', one JSON body frame per line "
      "(docs/protocol.md); 'pipe', a bridge's length-prefixed protobuf "
      "messages (docs/bridges.md).");
  struct Options {
    ClientOptions client;
    SimSourceOptions sim;
    std::string server = "127.0.0.1:7300";
    std::string source = "sim";
    std::string file;
    uint32_t sensor_id = 1;
    double speed = 1;
    bool json = false;
    std::optional<std::string> token, token_file;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--server", o->server,
                  "HOST:PORT of the server (default 127.0.0.1:7300)");
  AddTokenOptions(cmd, &o->token, &o->token_file, "The server's token");
  cmd->add_option("--source", o->source,
                  "Where frames come from: sim, replay, ntu, stdin or pipe "
                  "(default sim)")
      ->check(CLI::IsMember({"sim", "replay", "ntu", "stdin", "pipe"}));
  cmd->add_option("--rig", o->sim.rig,
                  "sim: rig preset or file (default thesis4)");
  cmd->add_option("--sensor", o->sim.sensor_index,
                  "sim: which sensor of the rig, from 0")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--motion", o->sim.motion,
                  "sim: motion name or mocap file (default walk_arm_swing)");
  cmd->add_option("--seed", o->sim.seed, "sim: scene seed (default 1)");
  cmd->add_option("--people", o->sim.people,
                  "sim: people in the scene, 1-6 (default 1; more walk the "
                  "same motion around a 1.5 m circle)")
      ->check(CLI::Range(1, 6));
  cmd->add_flag("!--no-wand-detection", o->sim.detects_wand,
                "sim: find no wand in its own depth frames; send them for the "
                "server to search, as a bridge from a vendor's SDK does");
  cmd->add_option("--floor-marks", o->sim.floor_marks,
                  "sim: when the server calibrates, the simulated user sets "
                  "the wand on the floor marks at the start and again when "
                  "asked (start, the default), only when the server asks "
                  "(asked), or never (never): for testing the server "
                  "without them")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, SimSourceOptions::FloorMarking>{
              {"start", SimSourceOptions::FloorMarking::kAtStart},
              {"asked", SimSourceOptions::FloorMarking::kWhenAsked},
              {"never", SimSourceOptions::FloorMarking::kNever}},
          CLI::ignore_case));
  cmd->add_flag("--triggered", o->sim.triggered,
                "sim: capture at the same instants as every other sensor "
                "(as if triggered together; by default each has its own "
                "phase)");
  cmd->add_option("--seconds", o->sim.seconds,
                  "sim: how long to stream (default 10)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--file", o->file, "replay, ntu: the file to send");
  cmd->add_option("--sensor-id", o->sensor_id,
                  "replay: which sensor of the recording; ntu, stdin, pipe: "
                  "the sensor id to announce (default 1)");
  cmd->add_option("--speed", o->speed,
                  "replay, ntu: this many times faster than recorded "
                  "(default 1)")
      ->check(CLI::Range(0.001, 1000.0));
  cmd->add_option("--connect-timeout", o->client.connect_timeout_s,
                  "Seconds to keep trying to connect (default 10)");
  cmd->add_flag("!--no-reconnect", o->client.reconnect,
                "End instead of reconnecting when the connection is lost");
  cmd->add_option("--clock-jump-at", o->sim.clock_jump_at_s,
                  "sim, for testing the server: the client's clock jumps at "
                  "this session time (seconds)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--clock-jump", o->sim.clock_jump_s,
                  "sim, for testing the server: by this many seconds "
                  "(with --clock-jump-at; default 0)")
      ->check(CLI::Range(-1e6, 1e6));
  cmd->add_option(
      "--protocol-version", o->client.protocol_version,
      "Protocol version to announce (for testing the server's refusal)");
  cmd->add_flag("--json", o->json, "Print a JSON summary on stdout");
  cmd->callback([o]() {
    auto token = ResolveToken(o->token, o->token_file);
    if (!token.ok()) ExitWithError("client", token.status());
    o->client.token = *token;
    const auto colon = o->server.rfind(':');
    if (colon == std::string::npos) {
      std::cerr << "trimo client: --server must be HOST:PORT, got '"
                << o->server << "'\n";
      std::exit(kExitBadInput);
    }
    o->client.host = o->server.substr(0, colon);
    try {
      const int port = std::stoi(o->server.substr(colon + 1));
      if (port < 1 || port > 65535) throw std::out_of_range("port");
      o->client.port = static_cast<uint16_t>(port);
    } catch (...) {
      std::cerr << "trimo client: bad port in --server '" << o->server << "'\n";
      std::exit(kExitBadInput);
    }
    auto fail = [](const Status& s) { ExitWithError("client", s); };
    std::unique_ptr<FrameSource> source;
    if ((o->source == "replay" || o->source == "ntu") && o->file.empty())
      fail(InvalidArgumentError("--source " + o->source + " needs --file"));
    if (o->source == "sim") {
      auto s = SimSource::Create(o->sim);
      if (!s.ok()) fail(s.status());
      source = std::move(*s);
    } else if (o->source == "replay") {
      auto s = FileSource::FromRecording(o->file, o->sensor_id, o->speed);
      if (!s.ok()) fail(s.status());
      source = std::move(*s);
    } else if (o->source == "ntu") {
      auto s = FileSource::FromNtu(o->file, o->sensor_id, o->speed);
      if (!s.ok()) fail(s.status());
      source = std::move(*s);
    } else if (o->source == "pipe") {
      auto s = PipeSource::Create(STDIN_FILENO, o->sensor_id);
      if (!s.ok()) fail(s.status());
      source = std::move(*s);
    } else {
      source = std::make_unique<StdinSource>(o->sensor_id);
    }
    auto s = RunClient(o->client, *source);
    if (!s.ok()) fail(s.status());
    // A bridge whose pipe broke: what it sent went out, but the session
    // did not end as it should have.
    if (const auto* pipe = dynamic_cast<const PipeSource*>(source.get());
        pipe != nullptr && !pipe->error().ok())
      fail(pipe->error());
    if (o->json) {
      std::cout << nlohmann::json{{"sensor_id", s->sensor_id},
                                  {"frames_sent", s->frames_sent},
                                  {"wand_observations", s->wand_observations},
                                  {"depth_frames_sent", s->depth_frames_sent},
                                  {"sync_replies", s->sync_replies},
                                  {"connections", s->connections},
                                  {"ended_because", s->ended_because}}
                       .dump(2)
                << "\n";
    } else {
      fmt::print(
          "sensor {}: sent {} body frames, {} wand observations and {} depth "
          "frames, answered {} clock syncs, {} connection(s); {}\n",
          s->sensor_id, s->frames_sent, s->wand_observations,
          s->depth_frames_sent, s->sync_replies, s->connections,
          s->ended_because);
    }
    std::exit(kExitOk);
  });
}

}  // namespace trimo
