#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "trimo/calib/calibration_file.h"
#include "trimo/exe/commands.h"
#include "trimo/formats/session_import.h"
#include "trimo/formats/text_file.h"
#include "trimo/report/view_consistency.h"
#include "trimo/server/offline_calibration.h"
#include "trimo/server/offline_fusion.h"
#include "trimo/util/progress.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// `stem`.suffix beside `out`: session.trec -> session.calibration.json.
std::string Beside(const std::string& out, const std::string& suffix) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

}  // namespace

void RegisterImportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import",
      "Bring in one body-tracking file per sensor (an Azure Kinect or "
      "Orbbec offline body tracker's JSON, an NTU RGB+D .skeleton, or a body "
      "CSV: docs/formats.md) as one trimo recording, every file put on the "
      "first's clock (from the motion the sensors saw, or --shared-clock). "
      "--calibrate then finds the sensors' poses from the people in view and "
      "--fuse fuses the session, as `trimo calibrate --method skeleton` and "
      "`trimo fuse` would.");
  struct Options {
    std::vector<std::string> files;
    std::string out;
    SessionImportOptions import;
    std::string csv_units, csv_axes, csv_time_unit;
    std::vector<std::string> offsets;
    bool calibrate = false, fuse = false, json = false, quiet = false;
    std::string calibration_out, fused_out;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("files", o->files, "One file per sensor (sensor 1, 2, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Recording to write")->required();
  cmd->add_flag("--shared-clock", o->import.shared_clock,
                "The files share one clock (hardware-synchronised devices): "
                "take their time stamps as they are");
  cmd->add_option("--offset", o->offsets,
                  "N:SECONDS: sensor N's clock offset to sensor 1's, known "
                  "otherwise (sensor 1's time = sensor N's + SECONDS); "
                  "repeat per sensor; the others are found from the motion "
                  "(or shared)");
  cmd->add_option("--max-offset", o->import.motion.max_offset_s,
                  "Without --shared-clock: the largest clock offset between "
                  "two files searched for, seconds (default 60)")
      ->check(CLI::Range(0.1, 86400.0));
  cmd->add_option("--csv-units", o->csv_units,
                  "Body CSV: m or mm (default: m for Kinect v2 joint names, "
                  "mm for the Azure Kinect's)");
  cmd->add_option("--csv-axes", o->csv_axes,
                  "Body CSV: kinect (+x to the sensor's left, +y up) or k4a "
                  "(+x right, +y down); default as the joint names' sensor");
  cmd->add_option("--csv-time-unit", o->csv_time_unit,
                  "Body CSV: s, ms, us or ns (default: the time column's "
                  "suffix, else s)");
  cmd->add_flag("--overwrite", o->import.overwrite,
                "Replace the output files if they exist");
  cmd->add_flag("--calibrate", o->calibrate,
                "Then find every sensor's pose from the people in view "
                "(written to --calibration-out)");
  cmd->add_option("--calibration-out", o->calibration_out,
                  "--calibrate: the calibration file (default: beside --out, "
                  "NAME.calibration.json)");
  cmd->add_flag("--fuse", o->fuse,
                "Then fuse the session with trimo's fusion (needs "
                "--calibrate), into --fused-out");
  cmd->add_option("--fused-out", o->fused_out,
                  "--fuse: the fused recording (default: beside --out, "
                  "NAME.fused.trec)");
  cmd->add_flag("--json", o->json, "Print a JSON summary on stdout");
  cmd->add_flag("--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o]() {
    auto fail = [](const Status& s) { ExitWithError("import", s); };
    for (const auto& [option, value] :
         {std::pair{"units", o->csv_units}, std::pair{"axes", o->csv_axes},
          std::pair{"time-unit", o->csv_time_unit}}) {
      if (value.empty()) continue;
      const Status s =
          ParseBodyCsvLayoutOption(option, value, &o->import.csv_layout);
      if (!s.ok()) fail(s);
    }
    for (const std::string& given : o->offsets) {
      const size_t colon = given.find(':');
      long long id = 0;
      double seconds = 0;
      if (colon == std::string::npos ||
          !ParseInt(given.substr(0, colon), &id) ||
          !ParseDouble(given.substr(colon + 1), &seconds) ||
          !std::isfinite(seconds) || std::abs(seconds) > 1e6 || id < 1 ||
          id > 1000000)
        fail(
            InvalidArgumentError("--offset " + given +
                                 ": expected N:SECONDS (sensor 2:-0.25, say)"));
      o->import.given_offsets_ns[static_cast<uint32_t>(id)] =
          SecondsToNanos(seconds);
    }
    if (o->fuse && !o->calibrate)
      fail(InvalidArgumentError(
          "--fuse needs --calibrate (or import, then `trimo fuse "
          "--calibration FILE`)"));
    if (o->calibration_out.empty())
      o->calibration_out = Beside(o->out, ".calibration.json");
    if (o->fused_out.empty()) o->fused_out = Beside(o->out, ".fused.trec");
    if (!o->import.overwrite) {
      // Every output is checked before the work starts.
      std::vector<std::string> outs = {o->out};
      if (o->calibrate) outs.push_back(o->calibration_out);
      if (o->fuse) outs.push_back(o->fused_out);
      for (const std::string& path : outs)
        if (std::filesystem::exists(path))
          fail(AlreadyExistsError(path +
                                  " exists (give --overwrite to replace it)"));
    }
    if (!o->quiet && !o->json)
      o->import.progress = [](const std::string& line) {
        std::cerr << "trimo import: " << line << "\n";
      };
    std::vector<std::filesystem::path> files(o->files.begin(), o->files.end());
    auto summary = ImportSession(files, o->out, o->import);
    if (!summary.ok()) fail(summary.status());
    nlohmann::json j = {{"out", o->out},
                        {"records", summary->records},
                        {"overlap_s", summary->overlap_s},
                        {"sensors", nlohmann::json::array()}};
    for (const ImportedSensor& s : summary->sensors) {
      j["sensors"].push_back(
          {{"sensor_id", s.sensor_id},
           {"file", s.file},
           {"format", s.format},
           {"model", s.model},
           {"frames", s.frames},
           {"frames_with_bodies", s.frames_with_bodies},
           {"max_bodies", s.max_bodies},
           {"duration_s", s.duration_s},
           {"clock", s.clock},
           {"offset_s", NanosToSeconds(s.offset_ns)},
           {"offset_uncertainty_s", NanosToSeconds(s.uncertainty_ns)},
           {"motion_correlation", s.correlation}});
    }
    if (!o->json) {
      fmt::print(
          "imported {} sensors into {} ({} records, {:.1f} s seen by "
          "all)\n",
          summary->sensors.size(), o->out, summary->records,
          summary->overlap_s);
      for (const ImportedSensor& s : summary->sensors) {
        const std::string clock =
            s.clock == "motion"
                ? fmt::format("offset {:+.4f} s +- {:.1f} ms from the motion",
                              NanosToSeconds(s.offset_ns),
                              NanosToSeconds(s.uncertainty_ns) * 1000)
            : s.clock == "shared" ? "the shared clock"
                                  : "the reference clock";
        fmt::print("  sensor {}: {} ({}, {}), {} frames over {:.1f} s, {}\n",
                   s.sensor_id, s.file, s.format, s.model, s.frames,
                   s.duration_s, clock);
      }
    }
    if (o->calibrate) {
      auto rec = ReadRecording(o->out);
      if (!rec.ok()) fail(rec.status());
      auto c =
          CalibrateRecordingOffline(*rec, o->out, CalibrationMethod::kSkeleton);
      if (!c.ok()) fail(c.status());
      const Status w = WriteCalibrationFile(c->calibration, o->calibration_out);
      if (!w.ok()) fail(w);
      nlohmann::json jc = {{"out", o->calibration_out},
                           {"residual_rms_m", c->calibration.residual_rms_m},
                           {"sensors", nlohmann::json::array()}};
      for (const SensorCalibration& s : c->calibration.sensors) {
        nlohmann::json js = {{"sensor_id", s.sensor_id},
                             {"residual_rms_m", s.residual_rms_m},
                             {"observations", s.observations}};
        if (s.position_uncertainty_m && s.rotation_uncertainty_deg) {
          js["position_uncertainty_m"] = *s.position_uncertainty_m;
          js["rotation_uncertainty_deg"] = *s.rotation_uncertainty_deg;
        }
        jc["sensors"].push_back(js);
      }
      j["calibration"] = jc;
      if (!o->json) {
        fmt::print(
            "calibrated from the people in view into {}: residual "
            "{:.1f} mm\n",
            o->calibration_out, c->calibration.residual_rms_m * 1000);
        for (const SensorCalibration& s : c->calibration.sensors) {
          fmt::print("  sensor {}: residual {:.1f} mm, {} observations{}\n",
                     s.sensor_id, s.residual_rms_m * 1000, s.observations,
                     s.position_uncertainty_m && *s.position_uncertainty_m > 0
                         ? fmt::format(", +-{:.0f} mm and +-{:.2f} deg",
                                       *s.position_uncertainty_m * 1000,
                                       *s.rotation_uncertainty_deg)
                         : std::string());
        }
      }
      // How well the views agree with it: what says, without ground
      // truth, whether the calibration fits the session.
      auto v = MeasureViewConsistency(*rec, c->calibration);
      if (v.ok()) {
        j["views"] = nlohmann::json::array();
        for (const PairAgreement& p : v->pairs)
          j["views"].push_back({{"sensors", {p.a, p.b}},
                                {"median_m", p.median_m},
                                {"p90_m", p.p90_m},
                                {"fit_median_m", p.fit_median_m},
                                {"fit_p90_m", p.fit_p90_m}});
        j["views_worst_ratio"] = v->worst_ratio;
        if (!o->json) {
          fmt::print("views agree: ");
          for (const PairAgreement& p : v->pairs)
            fmt::print("{}{}-{} {:.0f} mm (best fit {:.0f})",
                       &p == &v->pairs.front() ? "" : ", ", p.a, p.b,
                       p.median_m * 1000, p.fit_median_m * 1000);
          fmt::print("; worst {:.2f} times the best fit's (median)\n",
                     v->worst_ratio);
        }
      }
      if (o->fuse) {
        OfflineFusionOptions fo;
        fo.calibration = c->calibration;
        fo.overwrite = o->import.overwrite;
        Progress bar("trimo import: fuse", o->quiet || o->json);
        fo.progress = [&](double f) { bar.Update(f); };
        auto f = FuseRecordingOffline(o->out, o->fused_out, fo);
        bar.Done();
        if (!f.ok()) fail(f.status());
        j["fused"] = {{"out", o->fused_out},
                      {"fused_frames", f->fused_frames},
                      {"people", f->people}};
        if (!o->json)
          fmt::print("fused {} body frames into {} frames ({} people): {}\n",
                     f->body_frames, f->fused_frames, f->people, o->fused_out);
      }
    }
    if (o->json) std::cout << j.dump(2) << "\n";
    std::exit(kExitOk);
  });
}

}  // namespace trimo
