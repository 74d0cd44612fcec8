#pragma once

#include <ostream>
#include <string>

namespace trimo {

// What a long command tells its user on stdout while it works: steps, a
// line each, and progress, redrawn in place on a terminal and written as a
// line per update elsewhere (so that a file or a pipe keeps every line).
// Log lines (spdlog, on stderr) are for what is not progress, so nothing is
// printed twice. Quiet: nothing at all (results are printed elsewhere).
//
// Not thread-safe; one per command.
class Console {
 public:
  // On `out`; `terminal` says whether it is one (progress redrawn in place).
  Console(std::ostream& out, bool terminal, bool quiet);
  // On stdout, a terminal if isatty says so.
  explicit Console(bool quiet);
  ~Console();

  // A line of its own (ends a progress line first).
  void Step(const std::string& line);
  // Replaces the previous progress line on a terminal; a new line elsewhere.
  void Update(const std::string& line);
  // Leaves the last progress line as it is; what follows starts below it.
  void EndUpdates();

 private:
  std::ostream& out_;
  bool terminal_;
  bool quiet_;
  bool open_ = false;  // a progress line without its newline yet
};

}  // namespace trimo
