#include "trimo/util/console.h"

#include <gtest/gtest.h>

#include <sstream>

namespace trimo {
namespace {

TEST(Console, ElsewhereEveryUpdateIsALine) {
  std::ostringstream out;
  {
    Console c(out, /*terminal=*/false, /*quiet=*/false);
    c.Step("calibrating");
    c.Update("  5 s 10 positions");
    c.Update(" 10 s 20 positions");
    c.Step("calibrated");
  }
  EXPECT_EQ(out.str(),
            "calibrating\n  5 s 10 positions\n 10 s 20 positions\n"
            "calibrated\n");
}

TEST(Console, OnATerminalProgressIsRedrawnInPlace) {
  std::ostringstream out;
  {
    Console c(out, /*terminal=*/true, /*quiet=*/false);
    c.Step("calibrating");
    c.Update("5 s");
    c.Update("10 s");
    c.Step("calibrated");
    c.Update("0 s frames");
  }  // the open progress line is ended
  EXPECT_EQ(out.str(),
            "calibrating\n\r5 s\x1b[K\r10 s\x1b[K\ncalibrated\n"
            "\r0 s frames\x1b[K\n");
}

TEST(Console, QuietSaysNothing) {
  std::ostringstream out;
  {
    Console c(out, true, /*quiet=*/true);
    c.Step("a");
    c.Update("b");
    c.EndUpdates();
  }
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace trimo
