#include <fmt/format.h>

#include <cstdlib>
#include <iostream>

#include "trimo/eval/evals.h"
#include "trimo/exe/commands.h"
#include "trimo/util/progress.h"

namespace trimo {

void RegisterEvalCommand(CLI::App& app) {
  auto* eval =
      app.add_subcommand("eval",
                         "Accuracy evaluations on simulated data with ground "
                         "truth: the thesis's tables, its methods "
                         "and trimo's side by side. Tables on stdout; --json "
                         "gives {\"rows\": [...]} in SI units.");
  eval->require_subcommand(1);
  struct Entry {
    const char* name;
    const char* help;
    StatusOr<EvalTable> (*run)(const EvalOptions&);
  };
  static const Entry kEntries[] = {
      {"solver",
       "Table 3.1: Gauss-Newton's propagation error and time per solve for "
       "C_threshold 1 to 1e-6 "
       "and three measurement error ranges (4 sensors, 5000 sets each), and "
       "trimo's fusion on the "
       "same data",
       &EvalSolver},
      {"methods",
       "Table 4.2: geometric, linear, nls and trimo for a static point 2 m "
       "from 3, 4, 8 and 16 "
       "sensors; MAE, spread, the Cramer-Rao bound and each method's "
       "efficiency",
       &EvalMethods},
      {"tracking",
       "Table 4.3: head, shoulder, elbow, wrist, hip, knee and ankle MAE of "
       "the thesis's methods and "
       "trimo on walking (default: the CMU walk in data/mocap, rig thesis4, 35 "
       "s)",
       &EvalTracking},
      {"occlusion",
       "Table 4.1: arm joints on arm swing and leg joints on crossed-leg "
       "steps, MAE with and without "
       "occlusion compensation, the thesis's way and trimo's (rig thesis4, 15 "
       "s each)",
       &EvalOcclusion},
      {"sync",
       "Table 4.5: clock error of frame time stamps mapped to server time, the "
       "thesis's way (the "
       "latest exchange) and trimo's (NTP clock filter and drift), 4 clients x "
       "600 s, two networks",
       &EvalSync},
      {"calibration",
       "Self-calibration on rendered depth images: wand position error of the "
       "thesis's method and trimo's against distance (0.8-4 m) and angle off "
       "axis (figure 4.3); per-sensor pose error (mm, degrees) of the moving "
       "wand, the two-position method and people for thesis4 and ring8 "
       "(--rig for one), with the fused MAE each gives (--seconds: how long "
       "the wand is waved, default 20)",
       &EvalCalibration},
      {"realism",
       "Simulator realism: per sensor stream, frame-to-frame jitter (robust "
       "and std) and jumps over 5 cm by joint class, bone-length std and "
       "the Inferred share, beside real Kinect v2 recordings (NTU RGB+D) and "
       "against the targets; for FILE... (recordings, NTU .skeleton files) "
       "or, without files, the simulator's reference sessions (static and "
       "arm_swing, 3 and 4 sensors at 3 m, --seconds default 60)",
       &EvalRealism},
      {"bias",
       "The tracker's systematic errors in the simulator beside real Kinect "
       "v2: a side view's skeleton turned toward its sensor (NTU RGB+D's "
       "three cameras at -45, 0, +45 degrees, the person facing one), the "
       "Inferred share per view, a torso rotation's shoulder and hip gain "
       "seen from the front, and the error left after a rigid fit and a "
       "constant offset per joint (RMS, faster than 1 s, autocorrelation "
       "time, share over 100 mm) on KERAAL-like exercises; --seconds "
       "default 30. With FILE...: the same gains and residual of real Kinect "
       "v2 files against the marker clusters recorded with them, in "
       "KERAAL's layout",
       &EvalBias},
      {"sweep",
       "Silent failures across runs: for 10 seeds (--sets) x six motions "
       "(--motion for one) x thesis4 and ring8 (--rig for one), the fused "
       "MAE of --seconds (default 10) of capture, the left/right joints "
       "against the truth and its mirror (a mirrored session), and the wand "
       "calibration's worst sensor with the person walking in view; the "
       "worst MAE against the median",
       &EvalSweep},
      {"alignment",
       "The live pipeline's time alignment: fused MAE of the CMU walk "
       "(--motion) with the sensors' own capture phases against the same "
       "seeds (--sets, default 8) triggered together; aligned in real "
       "time, with a 50 ms look-ahead and as captured; thesis4 and ring8 "
       "(--rig for one), --seconds default 20",
       &EvalAlignment},
      {"kinematics",
       "Joint angles and gait: RMSE of hip, knee, ankle, shoulder and elbow "
       "angles from the inverse kinematics on trimo's fusion and on the "
       "thesis's nls against the same on the true joints (knees and elbows "
       "also against the true segments), and cadence, step length and "
       "stride time against the true joints' gait; the CMU walks, the "
       "circular walk and arm swing (--motion for one) on thesis3, thesis4 "
       "and ring8 (--rig for one), --seconds default 20",
       &EvalKinematics},
      {"faults",
       "Faults injected into real trimo processes on loopback: client "
       "kills and restarts (--sets, default 50), a server SIGKILL and "
       "restart, network stalls of 0.5, 2 and 4 s, idle and slow peers, "
       "an unauthenticated flood and wrong tokens, a server out of "
       "descriptors, a half-open connection, a sensor with the token "
       "misbehaving, the viewer read from elsewhere, hostile files, a "
       "client clock jumping +-1 h; frames sent, recorded and lost, fused "
       "frames, peak memory, time to recover; about 2 min plus 1 s a kill",
       &EvalFaults},
      {"depth-calibration",
       "Wand calibration with the wand found by the clients and by the "
       "server in their depth frames (5 and 10 Hz), live on loopback with "
       "a person walking: pose errors, the server's CPU while the wand is "
       "waved, how late body frames arrive meanwhile; thesis4 and ring8 "
       "(--rig for one), --seconds the waving (default 20); with and "
       "without the floor marks; about 8 min",
       &EvalDepthCalibration},
      {"floor-marks",
       "Why wand floor marks are missed: the marks seen through rendered "
       "depth with each cause put in turn (a walker, a loaded client, a "
       "clock known late, a hurried user); per cause the runs whose marks "
       "were found and why each missed mark was; thesis4 and ring8 (--rig "
       "for one), --sets runs (default 6); about 5 min",
       &EvalFloorMarks},
      {"import",
       "Body trackers' files in: a two-person session (thesis4, --seconds "
       "default 60, --sets seeds default 2) written as Azure Kinect JSON, "
       "NTU RGB+D and body CSV files, imported (clocks from the motion or "
       "shared), calibrated from people and fused; time taken, clock "
       "offset errors, calibration errors and the MAE beside the same "
       "session as trimo recorded it",
       &EvalImport},
      {"consistency",
       "How well a recording's views agree, without ground truth: per pair "
       "of sensors and per joint the same joint seen by two sensors after "
       "the calibration (--calibration FILE, else the recording's poses) "
       "beside what the pair's best rigid fit leaves; per sensor its share "
       "of the session in view and its calibration's uncertainty",
       &EvalConsistency},
  };
  for (const Entry& e : kEntries) {
    auto* cmd = eval->add_subcommand(e.name, e.help);
    auto opts = std::make_shared<EvalOptions>();
    auto json = std::make_shared<bool>(false);
    auto quiet = std::make_shared<bool>(false);
    cmd->add_option(
        "--motion", opts->motion,
        "Session evaluations (tracking, occlusion, realism, sweep): motion "
        "instead "
        "of the default, a "
        ".bvh/.amc/.c3d file or a parametric motion name; the point "
        "evaluations have none");
    cmd->add_option(
        "--rig", opts->rig,
        "Sensor layout: a preset (thesis4, thesis3, ring8, ringN) or a rig "
        "file "
        "(solver, tracking, occlusion; methods and realism build their own "
        "rings)");
    cmd->add_option("--seed", opts->seed, "Random seed (default 1)");
    cmd->add_option("--seconds", opts->seconds,
                    "Session length for session evaluations")
        ->check(CLI::Range(0.1, 3600.0));
    cmd->add_option("--sets", opts->sets,
                    "Monte Carlo sets per row for point evaluations; "
                    "seeds per motion for sweep")
        ->check(CLI::Range(1, 10000000));
    cmd->add_option(
        "--scenario", opts->scenario,
        "Scenario file (JSON, as for trimo simulate) to take the error model, "
        "rig and "
        "people from; the options here override it (session evaluations)");
    if (std::string(e.name) == "realism") {
      cmd->add_option("files", opts->files,
                      "Recordings (.trec) or NTU RGB+D .skeleton files to "
                      "measure; none: the simulator's reference sessions");
    }
    if (std::string(e.name) == "bias") {
      cmd->add_option("files", opts->files,
                      "Kinect and marker files in KERAAL's text layout, in "
                      "pairs (the n-th Kinect file with the n-th marker "
                      "file); none: the simulator");
    }
    if (std::string(e.name) == "consistency") {
      cmd->add_option("recording", opts->files,
                      "The recording (with body frames) to measure")
          ->required()
          ->expected(1);
      cmd->add_option("--calibration", opts->calibration,
                      "Calibration file of the recording's sensors "
                      "(default: the recording's own poses)");
    }
    cmd->add_flag("--json", *json,
                  "Print one JSON object with the rows instead of the table");
    cmd->add_flag("--quiet", *quiet,
                  "No progress on stderr (the table is still printed)");
    cmd->callback([e, opts, json, quiet]() {
      Progress bar(std::string("trimo eval ") + e.name, *quiet);
      opts->progress = [&bar](double f) { bar.Update(f); };
      auto table = e.run(*opts);
      bar.Done();
      if (!table.ok())
        ExitWithError(fmt::format("eval {}", e.name), table.status());
      if (*json) {
        std::cout << table->ToJson().dump(2) << "\n";
      } else {
        table->Print(std::cout);
      }
      std::exit(kExitOk);
    });
  }
}

}  // namespace trimo
