#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "trimo/exe/commands.h"
#include "trimo/sim/simulation_writer.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/progress.h"

namespace trimo {

void RegisterSimulateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate",
      "Simulate a capture session: real or parametric human motion seen by "
      "virtual Kinect v2 sensors with the error model of docs/simulator.md. "
      "Writes a recording with every sensor's body frames (stamped in its "
      "client's clock), optional depth frames, and the ground truth (joint "
      "positions, sensor poses, clock offsets). The same seed gives the "
      "same bytes.");
  struct Options {
    std::string scenario, rig, out, wand, sensor_model;
    std::vector<std::string> motions;
    double seconds = 0;
    long long seed = -1;
    int depth_every = -1;
    bool overwrite = false, json = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option(
      "--scenario", o->scenario,
      "Scenario file (JSON) saying all of it; the options below override it");
  cmd->add_option(
      "--motion", o->motions,
      "Motion of a person: static, arm_swing, crossed_legs, walk_arm_swing, "
      "or a .bvh/.amc/.c3d file (repeat for several people). Default: "
      "walk_arm_swing");
  cmd->add_option(
      "--rig", o->rig,
      "Sensor layout: thesis4, thesis3, ring8, ringN, or a rig file (.json). "
      "Default: thesis4");
  cmd->add_option("--sensor-model", o->sensor_model,
                  "kinect_v2 (default) or azure_kinect: the sensors' depth "
                  "cameras, ranges and body tracker errors (the error model "
                  "starts from the model's; a scenario's params are kept "
                  "only with its own sensor_model)")
      ->check(CLI::IsMember({"kinect_v2", "azure_kinect"}));
  cmd->add_option("--seconds", o->seconds,
                  "Session length in seconds (default 10)")
      ->check(CLI::Range(1e-3, 86400.0));
  cmd->add_option("--seed", o->seed, "Random seed (default 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--depth-every", o->depth_every,
         "Also record a depth frame with every Nth body frame of each sensor "
         "(0 = none, the default)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--wand", o->wand,
                  "Calibration wand in the scene: none, still or waved")
      ->check(CLI::IsMember({"none", "still", "waved"}));
  cmd->add_option("--out", o->out, "Recording to write")->required();
  cmd->add_flag("--overwrite", o->overwrite,
                "Replace the recording if it exists");
  cmd->add_flag("--json", o->json, "Print a JSON summary on stdout");
  cmd->add_flag("--quiet", o->quiet,
                "No progress on stderr (errors and the results still "
                "printed)");
  cmd->callback([o]() {
    Scenario scenario;
    if (!o->scenario.empty()) {
      auto s = ReadScenario(o->scenario);
      if (!s.ok()) {
        std::cerr << "trimo simulate: " << PrintableText(s.status().message())
                  << "\n";
        std::exit(kExitBadInput);
      }
      scenario = *s;
    }
    if (!o->motions.empty()) {
      scenario.people.clear();
      const double spacing = 1.2;
      for (size_t i = 0; i < o->motions.size(); ++i) {
        PersonScenario p;
        p.motion = o->motions[i];
        p.position_xz = {
            spacing * (static_cast<double>(i) -
                       0.5 * static_cast<double>(o->motions.size() - 1)),
            0};
        scenario.people.push_back(p);
      }
    }
    if (!o->rig.empty()) scenario.rig = o->rig;
    if (const auto m = SensorModelFromName(o->sensor_model);
        m && *m != scenario.sensor_model) {
      scenario.sensor_model = *m;
      scenario.params = SimulationParamsFor(*m);
    }
    if (o->seconds > 0) scenario.seconds = o->seconds;
    if (o->seed >= 0) scenario.seed = static_cast<uint64_t>(o->seed);
    if (o->depth_every >= 0) scenario.depth.every_n_frames = o->depth_every;
    if (o->wand == "none") {
      scenario.wand.reset();
    } else if (!o->wand.empty()) {
      WandSpec w;
      w.waved = o->wand == "waved";
      scenario.wand = w;
    }
    Progress bar("trimo simulate", o->quiet);
    auto summary = WriteSimulation(scenario, o->out, o->overwrite,
                                   [&](double f) { bar.Update(f); });
    bar.Done();
    if (!summary.ok()) ExitWithError("simulate", summary.status());
    if (o->json) {
      nlohmann::json j;
      j["out"] = o->out;
      j["rig"] = summary->rig;
      j["duration_s"] = summary->seconds;
      j["seed"] = scenario.seed;
      j["sensors"] = nlohmann::json::array();
      for (const auto& [id, n] : summary->body_frames_by_sensor) {
        const auto d = summary->depth_frames_by_sensor.find(id);
        j["sensors"].push_back(
            {{"id", id},
             {"frames", n},
             {"depth_frames",
              d == summary->depth_frames_by_sensor.end() ? 0 : d->second}});
      }
      j["ground_truth_frames"] = summary->ground_truth_frames;
      j["records"] = summary->records;
      j["bytes"] = summary->bytes;
      std::cout << j.dump(2) << "\n";
    } else {
      fmt::print("wrote {}: rig {}, {:.1f} s, {} records, {:.1f} MB\n", o->out,
                 summary->rig, summary->seconds, summary->records,
                 summary->bytes / 1e6);
      for (const auto& [id, n] : summary->body_frames_by_sensor) {
        const auto& st = summary->joint_states_by_sensor[id];
        const double all =
            std::max<double>(1, static_cast<double>(st[0] + st[1] + st[2]));
        fmt::print(
            "  sensor {:<3} {} body frames; joints {:.1f}% tracked, {:.1f}% "
            "inferred, "
            "{:.1f}% not tracked\n",
            id, n, 100 * st[2] / all, 100 * st[1] / all, 100 * st[0] / all);
      }
    }
    std::exit(kExitOk);
  });
}

}  // namespace trimo
