#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "trimo/util/status.h"

namespace trimo {

// One four-timestamp exchange (thesis eq. 3.1, Fig. 3.3): the server sends
// at T1 (server clock), the client receives at T2 and replies at T3
// (client clock), the server receives at T4 (server clock).
struct SyncSample {
  int64_t t1_server_ns = 0;
  int64_t t2_client_ns = 0;
  int64_t t3_client_ns = 0;
  int64_t t4_server_ns = 0;

  // Client clock minus server clock, assuming a symmetric path (eq. 3.2's
  // E with the sign that maps client to server: t_server = t_client -
  // offset).
  int64_t OffsetNs() const {
    return ((t2_client_ns - t1_server_ns) + (t3_client_ns - t4_server_ns)) / 2;
  }
  // Round-trip network delay, excluding the client's turnaround.
  int64_t RoundTripNs() const {
    return (t4_server_ns - t1_server_ns) - (t3_client_ns - t2_client_ns);
  }
};

// The thesis's estimate (section 3.3): the offset and delay of the latest
// exchange, used as they are.
class ThesisClockSync {
 public:
  void Add(const SyncSample& s) { last_ = s; }
  bool ready() const { return last_.has_value(); }
  int64_t ClientToServer(int64_t t_client_ns) const {
    return last_ ? t_client_ns - last_->OffsetNs() : t_client_ns;
  }

 private:
  std::optional<SyncSample> last_;
};

// trimo's estimate of one client's clock, from the exchanges repeated for
// as long as it is connected. Every exchange bounds the offset theta
// (client minus server) from both sides, because no message arrives
// before it is sent:
//   T3 - T4 <= theta <= T2 - T1.
// With a drifting clock, theta(t) = a + b t is a line, and each exchange
// puts an upper bound on it at T1 and a lower bound at T4. trimo takes the
// line with the most room between the bounds of the window's exchanges
// (the one deepest inside all of them), and reports as its error bound
// how far any other line that keeps to them all reaches now: the true
// line is one of them. Only the fastest message in each direction decides
// the answer, so the error shrinks like the jitter over the number of
// exchanges, not over its square root, and a slow or queued reply (a busy
// link or client) never moves it. This is the NTP clock filter's idea
// (RFC 5905 section 10: trust the least-delayed exchange) taken to each
// direction on its own, and the drift found as in Moon, Skelly and
// Towsley's linear-programming skew estimate, from both directions at
// once.
// A clock that jumps (exchanges that fall outside the room by far,
// several in a row) restarts the estimate.
// Not thread-safe; one per client.
class ClockSync {
 public:
  struct Options {
    int window = 1024;                        // exchanges kept at most...
    int64_t window_ns = 30'000'000'000;       // ... and for at most this long
    int64_t min_drift_span_ns = 500'000'000;  // drift 0 until this long
    double max_drift = 1e-3;                  // |b| at most 1000 ppm
    int64_t jump_threshold_ns = 1'000'000;    // this far outside the room...
    int jump_count = 3;                       // ... this many times in a row

    // OK, or an error naming the first option out of its range.
    Status Check() const;
  };
  ClockSync() = default;
  explicit ClockSync(Options o) : options_(o) {}

  void Add(const SyncSample& sample);
  bool ready() const { return !samples_.empty(); }
  // Server time of a client time stamp.
  int64_t ClientToServer(int64_t t_client_ns) const;
  // The client's clock at server time `t_server_ns` (the inverse).
  int64_t ServerToClient(int64_t t_server_ns) const;
  // Client clock minus server clock at server time t, and the drift
  // (dimensionless: 2e-5 = 20 ppm).
  double OffsetAt(int64_t t_server_ns) const;
  double drift() const { return slope_; }
  // How far the offset now can be from the estimate, given every
  // exchange's bounds and a drift within max_drift (a path that is slower
  // one way at every exchange shifts the offset within the room, which no
  // exchange can tell).
  int64_t ErrorBoundNs() const { return bound_ns_; }
  int jumps_detected() const { return jumps_; }
  int samples() const { return static_cast<int>(samples_.size()); }

 private:
  // The lowest upper bound and the highest lower bound the exchanges put
  // on a line of slope b now (at t_ref_, relative to base_).
  double LowestUpper(double b) const;
  double HighestLower(double b) const;
  void Fit();

  Options options_;
  std::deque<SyncSample> samples_;
  std::deque<SyncSample> suspects_;  // exchanges outside the room
  int64_t t_ref_ = 0;                // the newest exchange's T4
  int64_t base_ = 0;                 // offsets relative to this, for precision
  double intercept_ = 0;             // offset at t_ref_, relative to base_
  double slope_ = 0;
  int64_t bound_ns_ = 0;
  int jumps_ = 0;
  // The corners of the bounds that can bind a line: (ns from t_ref_, ns
  // from base_).
  std::vector<std::pair<double, double>> upper_;
  std::vector<std::pair<double, double>> lower_;
};

}  // namespace trimo
