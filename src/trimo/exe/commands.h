#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "trimo/calib/calibration_file.h"
#include "trimo/formats/recording.h"
#include "trimo/server/capture_server.h"
#include "trimo/util/status.h"

namespace trimo {

// Each Register* adds one subcommand to the `trimo` app. The callback runs
// the job and ends the process with its exit code: 0 on success, 1 when
// the job failed, 2 for bad options or input.

void RegisterInfoCommand(CLI::App& app);
void RegisterSimulateCommand(CLI::App& app);
void RegisterEvalCommand(CLI::App& app);
void RegisterFuseCommand(CLI::App& app);
void RegisterServerCommand(CLI::App& app);
void RegisterClientCommand(CLI::App& app);
void RegisterExportCommand(CLI::App& app);
void RegisterCalibrateCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);
void RegisterReportCommand(CLI::App& app);
void RegisterImportCommand(CLI::App& app);

// Exit codes shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;
// Done, but a wand calibration's world frame is a fallback (the floor in
// the depth images, the people, a camera's own): its floor marks were not
// found. `calibrate`, `demo` and `server --calibrate-seconds` end so; the
// JSON's floor_marks_found says the same.
inline constexpr int kExitNoFloorMarks = 3;

// kExitNoFloorMarks for a wand calibration whose world frame is not its
// floor marks', else kExitOk (the other methods have no floor marks).
inline int ExitCodeForWorldFrame(const Calibration& c) {
  return c.method == CalibrationMethod::kWand &&
                 c.world_frame != WorldFrame::kFloorMarks
             ? kExitNoFloorMarks
             : kExitOk;
}

// The exit code for a failed job: 2 for bad options or input (invalid,
// missing, not usable as given, an output that exists, a wrong token), 1
// for the rest (a peer unreachable, a solve that failed inside).
inline int ExitCodeFor(StatusCode c) {
  switch (c) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
    case StatusCode::kAlreadyExists:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kPermissionDenied:
      return kExitBadInput;
    default:
      return kExitFailed;
  }
}

// Prints "trimo COMMAND: message" on stderr and exits with ExitCodeFor.
[[noreturn]] inline void ExitWithError(std::string_view command,
                                       const Status& s) {
  std::cerr << "trimo " << command << ": " << PrintableText(s.message())
            << "\n";
  std::exit(ExitCodeFor(s.code()));
}

// --token and --token-file (resolved with TRIMO_TOKEN by ResolveToken).
inline void AddTokenOptions(CLI::App* cmd, std::optional<std::string>* token,
                            std::optional<std::string>* token_file,
                            const std::string& what) {
  cmd->add_option("--token-file", *token_file,
                  what +
                      ": the first line of this file (or the TRIMO_TOKEN "
                      "environment variable, or --token)");
  cmd->add_option("--token", *token,
                  what +
                      " (on the command line, every user of this machine "
                      "can read it: prefer --token-file or TRIMO_TOKEN)");
}

// --wand-detection, --depth-rate: who finds the wand during a live
// calibration, and how often clients that send depth frames send them.
inline void AddWandDetectionOptions(CLI::App* cmd, WandDetectionSite* site,
                                    double* depth_rate_hz) {
  cmd->add_option("--wand-detection", *site,
                  "Who finds the wand while calibrating: auto (each client "
                  "that can, the server in the depth frames of those that "
                  "cannot), server (the server, for every client that sends "
                  "depth frames) or client (default auto)")
      ->transform(
          CLI::CheckedTransformer(std::map<std::string, WandDetectionSite>{
              {"auto", WandDetectionSite::kAuto},
              {"server", WandDetectionSite::kServer},
              {"client", WandDetectionSite::kClient}}))
      ->option_text("auto|server|client");
  cmd->add_option("--depth-rate", *depth_rate_hz,
                  "Depth frames a second each client is asked for while the "
                  "server finds the wand in them (default 10; 434 kB each at "
                  "512 x 424)")
      ->check(CLI::Range(0.5, 30.0));
}

// A damaged recording (its end cut or corrupt, as after a crash) is used
// up to the damage with a warning on stderr that says where; with
// `strict`, it is refused: "trimo COMMAND: ..." and exit 2.
inline void CheckRecordingDamage(const char* command, const std::string& path,
                                 const RecordingContents& recording,
                                 bool strict) {
  if (recording.tail_problem.empty()) return;
  const std::string what = fmt::format(
      "{} is damaged after its {} intact records ({} bytes not read: {})", path,
      recording.entries.size() + 1, recording.tail_bytes,
      PrintableText(recording.tail_problem));
  if (strict) {
    std::cerr << "trimo " << command << ": " << what
              << "; refused (--strict)\n";
    std::exit(kExitBadInput);
  }
  std::cerr << "trimo " << command << ": warning: " << what
            << "; using what comes before\n";
}

// --strict and --quiet for a command that reads one recording and
// writes what it finds (export, report).
inline void AddRecordingReadFlags(CLI::App* cmd, bool* strict, bool* quiet) {
  cmd->add_flag("--strict", *strict,
                "Refuse a damaged recording (exit 2) instead of using what "
                "comes before the damage with a warning");
  cmd->add_flag("--quiet", *quiet,
                "No progress on stderr (errors and the results still "
                "printed)");
}

// The recording at `path`; if it cannot be read, "trimo COMMAND: why" on
// stderr and exit 2; if it is damaged, as CheckRecordingDamage says.
inline RecordingContents ReadRecordingOrExit(const char* command,
                                             const std::string& path,
                                             bool strict) {
  auto recording = ReadRecording(path);
  if (!recording.ok()) ExitWithError(command, recording.status());
  CheckRecordingDamage(command, path, *recording, strict);
  return *std::move(recording);
}

// The calibration file at `path`; if it cannot be read, "trimo COMMAND:
// why" on stderr and exit 2.
inline Calibration ReadCalibrationOrExit(const char* command,
                                         const std::string& path) {
  auto c = ReadCalibrationFile(path);
  if (!c.ok()) {
    std::cerr << "trimo " << command << ": " << c.status().message() << "\n";
    std::exit(kExitBadInput);
  }
  return *std::move(c);
}

}  // namespace trimo
