#include "trimo/util/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace trimo {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)),
      terminal_(isatty(STDERR_FILENO) == 1),
      quiet_(quiet) {}

Progress::~Progress() { Done(); }

void Progress::Update(double fraction) {
  if (done_ || quiet_) return;
  const int percent =
      static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100 + 1e-9);
  if (terminal_) {
    if (percent == last_) return;
    const int filled = percent * 30 / 100;
    fmt::print(stderr, "\r{} [{}{}] {:3d}%", label_, std::string(filled, '='),
               std::string(30 - filled, ' '), percent);
    std::fflush(stderr);
  } else {
    if (percent / 10 == last_ / 10) return;
    fmt::print(stderr, "{}: {:3d}%\n", label_, percent);
  }
  last_ = percent;
}

void Progress::Done() {
  if (done_) return;
  if (last_ >= 0 && last_ < 100) Update(1.0);
  if (terminal_ && last_ >= 0) fmt::print(stderr, "\n");
  done_ = true;
}

}  // namespace trimo
