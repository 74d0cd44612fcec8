#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "trimo/exe/commands.h"
#include "trimo/formats/file_info.h"
#include "trimo/util/logging.h"

namespace trimo {
namespace {

nlohmann::json ToJson(const FileInfo& info) {
  nlohmann::json j;
  j["path"] = info.path;
  j["kind"] = info.kind;
  j["frames"] = info.frames;
  j["duration_s"] = info.duration_s;
  j["rate_hz"] = info.rate_hz;
  j["bodies"] = info.bodies;
  j["sensors"] = nlohmann::json::array();
  for (const auto& s : info.sensors) {
    nlohmann::json js = {
        {"id", s.id}, {"frames", s.frames}, {"depth_frames", s.depth_frames}};
    if (!s.model.empty()) js["model"] = s.model;
    if (!s.clock.empty()) js["clock"] = s.clock;
    if (s.clock_offset_s) js["clock_offset_s"] = *s.clock_offset_s;
    if (s.clock_uncertainty_s)
      js["clock_offset_uncertainty_s"] = *s.clock_uncertainty_s;
    if (!s.source_file.empty()) js["source_file"] = s.source_file;
    if (!s.source_format.empty()) js["source_format"] = s.source_format;
    j["sensors"].push_back(js);
  }
  j["joints"] = info.joints;
  j["markers"] = info.markers;
  if (!info.mapping.empty()) j["kinect_mapping"] = info.mapping;
  if (info.height_m > 0) j["head_to_foot_m"] = info.height_m;
  if (!info.units.empty()) j["units"] = info.units;
  if (info.kind == "recording") {
    j["messages"] = info.messages;
    j["has_ground_truth"] = info.has_ground_truth;
    j["ground_truth_frames"] = info.ground_truth_frames;
    j["body_frames_with_truth"] = info.body_frames_with_truth;
    uint64_t depth = 0;
    for (const auto& s : info.sensors) depth += s.depth_frames;
    j["depth_frames"] = depth;
    j["tail_problem"] = info.tail_problem;
    j["world_frame"] = info.world_frame;
    j["world_frame_description"] = info.world_frame_description;
  }
  return j;
}

void PrintText(const FileInfo& info) {
  fmt::print("{}\n", info.path);
  fmt::print("  kind        {}\n", info.kind);
  fmt::print("  frames      {}\n", info.frames);
  fmt::print("  duration    {:.3f} s\n", info.duration_s);
  fmt::print("  rate        {:.3f} Hz\n", info.rate_hz);
  if (info.joints) fmt::print("  joints      {}\n", info.joints);
  if (info.markers) fmt::print("  markers     {}\n", info.markers);
  if (info.bodies)
    fmt::print("  bodies      {} (most in one frame)\n", info.bodies);
  if (!info.units.empty()) fmt::print("  units       {}\n", info.units);
  if (!info.mapping.empty())
    fmt::print("  mapping     {} (to the 25 Kinect joints)\n", info.mapping);
  if (info.height_m > 0)
    fmt::print("  head-foot   {:.3f} m (first frame)\n", info.height_m);
  for (const auto& s : info.sensors) {
    std::string more;
    if (!s.model.empty()) more += ", " + s.model;
    if (!s.source_file.empty())
      more += fmt::format(", from {} ({})", s.source_file, s.source_format);
    if (s.clock == "simulated" && s.clock_offset_s)
      more += fmt::format(", simulated clock {:+.4f} s", *s.clock_offset_s);
    else if (s.clock == "motion" && s.clock_offset_s)
      more += fmt::format(", clock {:+.4f} s +- {:.1f} ms (from the motion)",
                          *s.clock_offset_s,
                          s.clock_uncertainty_s.value_or(0) * 1000);
    else if (s.clock == "given" && s.clock_offset_s)
      more += fmt::format(", clock {:+.4f} s (as given)", *s.clock_offset_s);
    else if (!s.clock.empty() && s.clock != "simulated")
      more += ", the " + s.clock + " clock";
    fmt::print("  sensor {:<4} {} body frames, {} depth frames{}\n", s.id,
               s.frames, s.depth_frames, more);
  }
  for (const auto& [kind, n] : info.messages) {
    fmt::print("  messages    {:<18} {}\n", kind, n);
  }
  if (info.kind == "recording") {
    std::string truth = "no";
    if (info.ground_truth_frames > 0) {
      truth = fmt::format("yes ({} frames)", info.ground_truth_frames);
    } else if (info.body_frames_with_truth > 0) {
      truth = fmt::format("yes (carried by {} body frames)",
                          info.body_frames_with_truth);
    } else if (info.has_ground_truth) {
      truth = "yes (the sensors' true poses)";
    }
    fmt::print("  ground truth {}\n", truth);
    fmt::print("  world frame {}\n",
               info.world_frame.empty()
                   ? "not recorded"
                   : info.world_frame + ": " + info.world_frame_description);
    fmt::print("  tail        {}\n",
               info.tail_problem.empty() ? "complete" : info.tail_problem);
  }
}

}  // namespace

void RegisterInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "info",
      "Describe files trimo reads: recordings (sensors, bodies, frames per "
      "sensor, duration, message counts), BVH, ASF/AMC, NTU RGB+D .skeleton, "
      "TRC and C3D (frames, rate, joints or markers, bodies, duration).");
  struct Options {
    std::vector<std::string> files;
    bool json = false;
  };
  auto opts = std::make_shared<Options>();
  cmd->add_option("files", opts->files, "Files to describe")->required();
  cmd->add_flag("--json", opts->json,
                "Print one JSON object on stdout (one per file in 'files' if "
                "several); fields in SI units");
  cmd->callback([opts]() {
    nlohmann::json all = nlohmann::json::array();
    int exit_code = kExitOk;
    for (const std::string& f : opts->files) {
      auto info = DescribeFile(f);
      if (!info.ok()) {
        std::cerr << "trimo info: " << PrintableText(info.status().message())
                  << "\n";
        exit_code = kExitBadInput;
        continue;
      }
      if (opts->json) {
        all.push_back(ToJson(*info));
      } else {
        PrintText(*info);
      }
    }
    if (opts->json && !all.empty()) {
      const nlohmann::json out =
          all.size() == 1 ? all[0] : nlohmann::json{{"files", all}};
      std::cout << out.dump(2) << "\n";
    }
    std::exit(exit_code);
  });
}

}  // namespace trimo
