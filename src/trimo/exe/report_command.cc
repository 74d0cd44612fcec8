#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "trimo/exe/commands.h"
#include "trimo/report/session_report.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/progress.h"

namespace trimo {

void RegisterReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "report",
      "Write a session's report as one HTML page that opens from disk: the "
      "session's counts, each sensor's pose and timing, the accuracy "
      "against ground truth where the recording has it, one person's joint "
      "angles (trimo's inverse kinematics) and gait (cadence, stride and "
      "step, stance, speed; hip, knee and ankle over the gait cycle) with "
      "plots. The recording needs fused frames (a server's, or trimo "
      "fuse's output).");
  struct Options {
    std::string in, out, method, views, calibration;
    uint64_t person = 0;
    bool json = false, quiet = false, strict = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("recording", o->in, "Recording with fused frames")
      ->required();
  cmd->add_option("--out", o->out, "HTML file to write")->required();
  cmd->add_option("--method", o->method,
                  "Only fused frames of this method (default: any)");
  cmd->add_option("--person", o->person,
                  "The person id to report (default: in each frame the "
                  "person with most joints)");
  cmd->add_option("--views", o->views,
                  "The recording with the sensors' own frames, for how well "
                  "the views agree (default: the recording itself, as a "
                  "server's has them; give the input of `trimo fuse`)");
  cmd->add_option("--calibration", o->calibration,
                  "The sensors' poses for how well the views agree (default: "
                  "the recording's own)");
  cmd->add_flag("--json", o->json,
                "Print the gait parameters and counts as JSON on stdout");
  AddRecordingReadFlags(cmd, &o->strict, &o->quiet);
  cmd->callback([o]() {
    auto fail = [](const Status& s) { ExitWithError("report", s); };
    Progress bar("trimo report", o->quiet);
    const RecordingContents rec =
        ReadRecordingOrExit("report", o->in, o->strict);
    bar.Update(0.2);
    SessionReportOptions options;
    options.method = o->method;
    options.person = o->person;
    auto report = AnalyseSession(rec, o->in, options);
    if (!report.ok()) fail(report.status());
    std::optional<Calibration> calibration;
    if (!o->calibration.empty())
      calibration = ReadCalibrationOrExit("report", o->calibration);
    {
      const RecordingContents views =
          o->views.empty() ? RecordingContents()
                           : ReadRecordingOrExit("report", o->views, o->strict);
      auto v =
          MeasureViewConsistency(o->views.empty() ? rec : views, calibration);
      if (v.ok()) {
        AddFusedShares(rec, &*v);
        report->consistency = *std::move(v);
      } else {
        report->consistency_problem =
            "How well the views agree is not known: " + v.status().message() +
            (o->views.empty() ? " (a fused recording has no sensors' frames: "
                                "give the recording it was fused from, "
                                "--views)"
                              : "");
      }
    }
    bar.Update(0.9);
    const Status written = WriteSessionReportHtml(*report, WebDir(), o->out);
    if (!written.ok()) fail(written);
    bar.Done();
    if (o->json) {
      nlohmann::json j = {{"in", o->in},
                          {"out", o->out},
                          {"fused_frames", report->fused_frames},
                          {"person", report->person_id},
                          {"angle_frames", report->angles.q.size()}};
      if (report->fused_mae_m) j["fused_mae_m"] = *report->fused_mae_m;
      j["world_frame"] = report->world_frame;
      j["world_frame_description"] = report->world_frame_description;
      if (report->consistency) {
        j["views"] = nlohmann::json::array();
        for (const PairAgreement& p : report->consistency->pairs)
          j["views"].push_back({{"sensors", {p.a, p.b}},
                                {"median_m", p.median_m},
                                {"p90_m", p.p90_m},
                                {"fit_median_m", p.fit_median_m},
                                {"fit_p90_m", p.fit_p90_m}});
        j["views_worst_ratio"] = report->consistency->worst_ratio;
      }
      if (report->gait) {
        const GaitParameters& p = report->gait->parameters;
        j["gait"] = {{"strides", p.strides},
                     {"cadence_steps_per_min", p.cadence_steps_per_min},
                     {"stride_time_s", p.stride_time_s},
                     {"stride_length_m", p.stride_length_m},
                     {"step_length_m", p.step_length_m},
                     {"stance_share", p.stance_share},
                     {"walking_speed_mps", p.walking_speed_mps}};
      } else {
        j["gait_problem"] = report->gait_problem;
      }
      std::cout << j.dump(2) << "\n";
    } else {
      fmt::print("wrote {} ({} frames of angles, person {}{})\n", o->out,
                 report->angles.q.size(), report->person_id,
                 report->gait ? fmt::format(", {} strides",
                                            report->gait->parameters.strides)
                              : ", no gait");
    }
    std::exit(kExitOk);
  });
}

}  // namespace trimo
