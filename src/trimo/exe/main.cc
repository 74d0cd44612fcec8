// The `trimo` command: one executable, one subcommand per job.

#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "trimo/exe/commands.h"
#include "trimo/util/logging.h"
#include "trimo/util/version.h"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{
      "trimo: distributed, self-calibrating markerless motion capture from "
      "several depth sensors with body tracking.",
      "trimo"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       std::string("trimo ") + trimo::TrimoVersion());
  // Logs always go to stderr; stdout is for results and --json.
  (void)trimo::SetUpLogging("info");
  std::string log_level = "info";
  app.add_option("--log-level", log_level,
                 "Log detail on stderr: trace, debug, info, warn, error, off")
      ->capture_default_str()
      ->check([](const std::string& level) {
        const trimo::Status s = trimo::SetUpLogging(level);
        return s.ok() ? std::string() : s.message();
      });

  trimo::RegisterInfoCommand(app);
  trimo::RegisterSimulateCommand(app);
#ifdef TRIMO_WITH_EVALS
  trimo::RegisterEvalCommand(app);
#endif
  trimo::RegisterFuseCommand(app);
  trimo::RegisterServerCommand(app);
  trimo::RegisterClientCommand(app);
  trimo::RegisterCalibrateCommand(app);
  trimo::RegisterExportCommand(app);
  trimo::RegisterImportCommand(app);
  trimo::RegisterReportCommand(app);
  trimo::RegisterDemoCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Protobuf writes a line to stderr for each malformed message it parses
  // (invalid UTF-8 in a string field): a hostile peer could fill the log
  // with them. The decoder reports each such message as an error of its
  // own; protobuf's words go to the debug log.
  google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*,
                                     int, const std::string& message) {
    spdlog::debug("protobuf: {}", trimo::PrintableText(message));
  });
  // The commands report their errors as Status; what still escapes (out
  // of memory, a library's exception) ends the process with its message
  // rather than an abort.
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trimo: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "trimo: an unknown exception\n");
  }
  return 1;
}
