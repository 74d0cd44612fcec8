#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "trimo/exe/commands.h"
#include "trimo/formats/c3d.h"
#include "trimo/formats/export.h"
#include "trimo/formats/sensor_export.h"
#include "trimo/util/progress.h"

namespace trimo {

void RegisterExportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export",
      "Export a recording's fused skeletons: trc (OpenSim markers, one "
      "person, mm), csv and json (every person and joint with its views and "
      "sigma), bvh (one person's rotations for animation tools), c3d (one "
      "person's joints as points for biomechanics tools, mm), mot and "
      "angles-csv (one person's joint angles from trimo's inverse "
      "kinematics, OpenSim's coordinate names, degrees). "
      "k4abt-json, ntu and sensor-csv write each sensor's own body frames "
      "instead, one file per sensor into the --out directory, as the Azure "
      "Kinect's offline body tracker, NTU RGB+D and a body CSV hold them "
      "(what `trimo import` reads). docs/formats.md describes each.");
  struct Options {
    std::string in, out, format, method;
    double rate_hz = 30;
    uint64_t person = 0;
    bool json = false, quiet = false, strict = false;
    bool recording_time = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("recording", o->in, "Recording with fused frames")
      ->required();
  cmd->add_option("--format", o->format,
                  "trc, csv, json, bvh, c3d, mot or angles-csv; per sensor: "
                  "k4abt-json, ntu or sensor-csv")
      ->required()
      ->check(CLI::IsMember({"trc", "csv", "json", "bvh", "c3d", "mot",
                             "angles-csv", "k4abt-json", "ntu", "sensor-csv"}));
  cmd->add_option("--out", o->out,
                  "File to write (per-sensor formats: a directory)")
      ->required();
  cmd->add_flag("--recording-time", o->recording_time,
                "k4abt-json, sensor-csv: stamp every sensor's frames in the "
                "recording's time (one clock, as hardware-synchronised "
                "devices have) instead of the sensor's own");
  cmd->add_option("--method", o->method,
                  "Only fused frames of this method (default: any)");
  cmd->add_option("--rate", o->rate_hz,
                  "trc, bvh, c3d, mot, angles-csv: frames per second of the "
                  "output (default 30)")
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--person", o->person,
                  "trc, bvh, c3d, mot, angles-csv: the person id to write "
                  "(default: in each frame the person with most joints)");
  cmd->add_flag("--json", o->json, "Print a JSON summary on stdout");
  AddRecordingReadFlags(cmd, &o->strict, &o->quiet);
  cmd->callback([o]() {
    auto fail = [](const Status& s) { ExitWithError("export", s); };
    Progress bar("trimo export", o->quiet);
    const RecordingContents rec =
        ReadRecordingOrExit("export", o->in, o->strict);
    bar.Update(0.5);
    static const std::map<std::string, SensorStreamFormat> kPerSensor = {
        {"k4abt-json", SensorStreamFormat::kK4abtJson},
        {"ntu", SensorStreamFormat::kNtuSkeleton},
        {"sensor-csv", SensorStreamFormat::kCsv}};
    if (auto per_sensor = kPerSensor.find(o->format);
        per_sensor != kPerSensor.end()) {
      auto files = WriteSensorStreams(rec, per_sensor->second, o->out,
                                      {.recording_time = o->recording_time});
      if (!files.ok()) fail(files.status());
      bar.Done();
      if (o->json) {
        nlohmann::json j = {{"in", o->in},
                            {"format", o->format},
                            {"files", nlohmann::json::object()}};
        for (const auto& [id, path] : *files)
          j["files"][std::to_string(id)] = path.string();
        std::cout << j.dump(2) << "\n";
      } else {
        for (const auto& [id, path] : *files)
          fmt::print("wrote {} (sensor {})\n", path.string(), id);
      }
      std::exit(kExitOk);
    }
    auto frames = FusedFramesOf(rec, o->method);
    if (!frames.ok()) fail(frames.status());
    Status written = Status::Ok();
    size_t out_frames = frames->size();
    uint64_t person = 0;
    if (o->format == "mot" || o->format == "angles-csv") {
      auto track = ResampleTrack(*frames, o->rate_hz, o->person);
      if (!track.ok()) fail(track.status());
      person = track->person_id;
      bar.Update(0.6);
      std::vector<double> t_s;
      std::vector<SkeletonSample> samples;
      SkeletonSamplesOf(*track, &t_s, &samples);
      auto angles = SolveTrack(t_s, samples, InverseKinematicsOptions{});
      if (!angles.ok()) fail(angles.status());
      out_frames = angles->q.size();
      written = o->format == "mot" ? WriteMot(*angles, o->out)
                                   : WriteAnglesCsv(*angles, o->out);
    } else if (o->format == "trc" || o->format == "bvh" || o->format == "c3d") {
      auto track = ResampleTrack(*frames, o->rate_hz, o->person);
      if (!track.ok()) fail(track.status());
      out_frames = track->frames.size();
      person = track->person_id;
      written = o->format == "trc"   ? WriteTrc(*track, o->out)
                : o->format == "c3d" ? WriteC3d(*track, o->out)
                                     : WriteBvh(*track, o->out);
    } else if (o->format == "csv") {
      written = WriteCsv(*frames, o->out);
    } else {
      written = WriteJson(*frames, o->out);
    }
    if (!written.ok()) fail(written);
    bar.Done();
    if (o->json) {
      nlohmann::json j = {{"in", o->in},
                          {"out", o->out},
                          {"format", o->format},
                          {"frames", out_frames}};
      if (person) j["person"] = person;
      std::cout << j.dump(2) << "\n";
    } else {
      fmt::print("wrote {} ({} frames{})\n", o->out, out_frames,
                 person ? fmt::format(", person {}", person) : "");
    }
    std::exit(kExitOk);
  });
}

}  // namespace trimo
