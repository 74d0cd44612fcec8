#pragma once

#include <string>

namespace trimo {

// Progress of long offline work on stderr: a bar redrawn in place on a
// terminal, a plain line every 10 % otherwise (logs, pipes, CI). Quiet:
// nothing (the commands' --quiet; their results still go to stdout).
class Progress {
 public:
  explicit Progress(std::string label, bool quiet = false);
  ~Progress();
  void Update(double fraction);  // 0..1
  void Done();

 private:
  std::string label_;
  bool terminal_;
  int last_ = -1;
  bool quiet_;
  bool done_ = false;
};

}  // namespace trimo
