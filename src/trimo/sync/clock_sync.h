#pragma once

#include <cstdint>
#include <deque>
#include <optional>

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
// as long as it is connected:
// - the NTP clock filter (RFC 5905 section 10): of the last 8 exchanges,
//   the one with the smallest round trip has the least path asymmetry, so
//   its offset is the one to trust;
// - drift by a least-squares line through those filtered offsets over the
//   last `window` of them;
// - a clock that jumps (its offsets stop fitting the line by far, several
//   times in a row) restarts the estimate.
// Not thread-safe; one per client.
class ClockSync {
 public:
  struct Options {
    int filter_size = 16;
    int window = 64;                         // filtered points in the drift fit
    int64_t jump_threshold_ns = 20'000'000;  // 20 ms off the line...
    int jump_count = 3;                      // ... this many times in a row
  };
  ClockSync() = default;
  explicit ClockSync(Options o) : options_(o) {}

  void Add(const SyncSample& sample);
  bool ready() const { return !points_.empty(); }
  // Server time of a client time stamp.
  int64_t ClientToServer(int64_t t_client_ns) const;
  // Client clock minus server clock at server time t, and the drift
  // (dimensionless: 2e-5 = 20 ppm).
  double OffsetAt(int64_t t_server_ns) const;
  double drift() const { return slope_; }
  // Half the best round trip seen recently: the offset's error bound from
  // path asymmetry alone.
  int64_t ErrorBoundNs() const { return best_round_trip_ns_ / 2; }
  int jumps_detected() const { return jumps_; }

 private:
  struct Point {
    int64_t t_server_ns;
    double offset_ns;
    double round_trip_ns;
  };
  void Fit();

  Options options_;
  std::deque<SyncSample> recent_;
  std::deque<Point> points_;
  double intercept_ = 0;  // offset at t_ref_
  double slope_ = 0;
  int64_t t_ref_ = 0;
  int64_t best_round_trip_ns_ = 0;
  int off_line_ = 0;
  int jumps_ = 0;
};

}  // namespace trimo
