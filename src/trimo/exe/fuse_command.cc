#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "trimo/calib/calibration_file.h"
#include "trimo/exe/commands.h"
#include "trimo/server/offline_fusion.h"
#include "trimo/util/progress.h"

namespace trimo {

void RegisterFuseCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("fuse",
                         "Fuse a recording offline with one method (trimo's or "
                         "one of the thesis's) and write the "
                         "fused skeletons to a new recording; with ground "
                         "truth in the input, print the error. A server's "
                         "recording is fused as its live session fused it "
                         "(the same frames again, unless options say "
                         "otherwise); a simulated one with its simulator "
                         "clocks and true poses. --calibration replaces the "
                         "poses of the sensors it lists.");
  struct Options {
    std::string in, out;
    OfflineFusionOptions fusion;
    std::string calibration;
    double rate_hz = -1, smooth_s = -1;
    bool no_align = false, json = false, quiet = false, strict = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("recording", o->in, "Recording to fuse")->required();
  cmd->add_option("--out", o->out, "Recording to write the fused frames to")
      ->required();
  cmd->add_option("--method", o->fusion.method,
                  "trimo, nls, linear or geometric (default trimo)")
      ->check(CLI::IsMember({"trimo", "nls", "linear", "geometric"}));
  cmd->add_option("--rate", o->rate_hz,
                  "Fused frames per second (0: one at each frame's capture "
                  "instant; default: the live session's, else 30)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--smooth", o->smooth_s,
                  "Look ahead this many seconds: every view is "
                  "interpolated between its frames around the instant "
                  "(default: the live session's, else 0)")
      ->check(CLI::Range(0.0, 2.0));
  cmd->add_flag("--no-align", o->no_align,
                "Fuse each sensor's newest frame as captured, not brought "
                "to the fused instant (the thesis's way)");
  cmd->add_option("--calibration", o->calibration,
                  "Calibration file with the poses of the sensors it lists "
                  "(default: those of the live session, or the simulator's "
                  "truth)");
  cmd->add_flag("--overwrite", o->fusion.overwrite,
                "Replace the output if it exists");
  cmd->add_flag("--json", o->json, "Print a JSON summary on stdout");
  cmd->add_flag("--strict", o->strict,
                "Refuse a damaged recording (exit 2) instead of fusing what "
                "comes before the damage (which the summary reports)");
  cmd->add_flag("--quiet", o->quiet,
                "No progress on stderr (errors and the results still "
                "printed)");
  cmd->callback([o]() {
    if (!o->calibration.empty())
      o->fusion.calibration = ReadCalibrationOrExit("fuse", o->calibration);
    if (o->rate_hz >= 0) o->fusion.rate_hz = o->rate_hz;
    if (o->smooth_s >= 0) o->fusion.lag_s = o->smooth_s;
    if (o->no_align) o->fusion.align = false;
    if (o->strict) {
      auto rec = ReadRecording(o->in);
      if (rec.ok()) CheckRecordingDamage("fuse", o->in, *rec, true);
    }
    Progress bar("trimo fuse", o->quiet);
    o->fusion.progress = [&](double f) { bar.Update(f); };
    auto s = FuseRecordingOffline(o->in, o->out, o->fusion);
    bar.Done();
    if (!s.ok()) ExitWithError("fuse", s.status());
    if (o->json) {
      nlohmann::json j;
      j["in"] = o->in;
      j["out"] = o->out;
      j["method"] = o->fusion.method;
      j["body_frames"] = s->body_frames;
      j["fused_frames"] = s->fused_frames;
      j["people"] = s->people;
      j["has_ground_truth"] = s->has_ground_truth;
      if (s->has_ground_truth) {
        j["mae_m"] = s->mae_m;
        j["mae_by_joint_m"] = s->mae_by_joint_m;
      }
      j["input_tail_problem"] = s->tail_problem;
      j["live_session"] = s->live_session;
      if (s->live_session) {
        j["live_frames"] = s->live_frames;
        j["live_frames_matched"] = s->live_frames_matched;
        j["live_max_difference_m"] = s->live_max_difference_m;
      }
      j["dropped_by_sensor"] = nlohmann::json::object();
      for (const auto& [id, n] : s->dropped_by_sensor)
        j["dropped_by_sensor"][std::to_string(id)] = n;
      std::cout << j.dump(2) << "\n";
    } else {
      fmt::print(
          "fused {} body frames into {} frames ({} people) with {}: {}\n",
          s->body_frames, s->fused_frames, s->people, o->fusion.method, o->out);
      if (s->has_ground_truth)
        fmt::print("  mean joint error against ground truth: {:.2f} cm\n",
                   100 * s->mae_m);
      if (s->live_session)
        fmt::print(
            "  against the live session: {} of its {} frames again, at most "
            "{:.3g} m apart\n",
            s->live_frames_matched, s->live_frames, s->live_max_difference_m);
      if (!s->tail_problem.empty())
        fmt::print("  input: {}\n", s->tail_problem);
    }
    std::exit(kExitOk);
  });
}

}  // namespace trimo
