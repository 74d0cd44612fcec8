#pragma once

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>

namespace trimo {

// Time stamps are int64 nanoseconds of a named clock; the variable name says
// which (t_client_ns, t_server_ns). These helpers only convert units.
inline constexpr int64_t kNanosPerSecond = 1'000'000'000;
inline constexpr int64_t kNanosPerMilli = 1'000'000;

inline constexpr double NanosToSeconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}
inline int64_t SecondsToNanos(double s) {
  return static_cast<int64_t>(std::llround(s * 1e9));
}

// This process's steady (monotonic) clock in ns.
inline int64_t SteadyNowNanos() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Wall-clock time since the Unix epoch in ns, for file headers only.
inline int64_t WallNowNanos() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// CPU time the calling thread has used, in seconds (for measuring what
// one thread of a process costs).
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace trimo
