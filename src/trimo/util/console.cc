#include "trimo/util/console.h"

#include <unistd.h>

#include <iostream>

namespace trimo {

Console::Console(std::ostream& out, bool terminal, bool quiet)
    : out_(out), terminal_(terminal), quiet_(quiet) {}

Console::Console(bool quiet)
    : Console(std::cout, isatty(STDOUT_FILENO) == 1, quiet) {}

Console::~Console() { EndUpdates(); }

void Console::Step(const std::string& line) {
  if (quiet_) return;
  EndUpdates();
  out_ << line << std::endl;
}

void Console::Update(const std::string& line) {
  if (quiet_) return;
  if (terminal_) {
    // Back to the start of the line, the new text, the rest cleared.
    out_ << '\r' << line << "\x1b[K" << std::flush;
    open_ = true;
  } else {
    out_ << line << std::endl;
  }
}

void Console::EndUpdates() {
  if (!open_) return;
  out_ << std::endl;
  open_ = false;
}

}  // namespace trimo
