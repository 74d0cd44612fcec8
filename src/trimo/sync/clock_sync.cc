#include "trimo/sync/clock_sync.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trimo {

void ClockSync::Add(const SyncSample& s) {
  if (s.RoundTripNs() < 0) return;  // impossible: a clock stepped mid-exchange
  if (samples_.size() >= 4) {
    // No line through the recent exchanges misses a consistent exchange's
    // bounds by more than the current error bound: one that does, again
    // and again, means the client's clock was set.
    const int64_t t_mid =
        s.t1_server_ns + (s.t4_server_ns - s.t1_server_ns) / 2;
    const double off =
        std::abs(static_cast<double>(s.OffsetNs()) - OffsetAt(t_mid)) -
        0.5 * static_cast<double>(s.RoundTripNs()) -
        static_cast<double>(bound_ns_);
    if (off > static_cast<double>(options_.jump_threshold_ns)) {
      suspects_.push_back(s);
      if (static_cast<int>(suspects_.size()) >= options_.jump_count) {
        ++jumps_;
        samples_.assign(suspects_.begin(), suspects_.end());
        suspects_.clear();
        Fit();
      }
      return;
    }
    suspects_.clear();
  }
  samples_.push_back(s);
  while (static_cast<int>(samples_.size()) > options_.window ||
         (samples_.size() > 1 &&
          s.t4_server_ns - samples_.front().t1_server_ns > options_.window_ns))
    samples_.pop_front();
  Fit();
}

void ClockSync::Room(double b, int64_t t_at, int64_t from, int64_t to,
                     double& lowest_upper, double& highest_lower) const {
  lowest_upper = std::numeric_limits<double>::infinity();
  highest_lower = -std::numeric_limits<double>::infinity();
  for (const SyncSample& s : samples_) {
    if (s.t4_server_ns < from || s.t4_server_ns >= to) continue;
    // theta <= T2 - T1 at T1 (the request took >= 0 to arrive) and
    // theta >= T3 - T4 at T4 (so did the reply), each carried to t_at
    // along the drift.
    lowest_upper =
        std::min(lowest_upper,
                 static_cast<double>(s.t2_client_ns - s.t1_server_ns - base_) -
                     b * static_cast<double>(s.t1_server_ns - t_at));
    highest_lower =
        std::max(highest_lower,
                 static_cast<double>(s.t3_client_ns - s.t4_server_ns - base_) -
                     b * static_cast<double>(s.t4_server_ns - t_at));
  }
}

void ClockSync::Fit() {
  if (samples_.empty()) return;
  t_ref_ = samples_.back().t4_server_ns;
  base_ = samples_.back().OffsetNs();
  const int64_t first = samples_.front().t4_server_ns;
  const int64_t end = t_ref_ + 1;
  // The drift: the middle of the room in the older half of the window
  // against the newer half. Each is decided by the fastest messages of its
  // half, and the halves are far apart, so the slope is known to about the
  // jitter over the number of exchanges over the window's length. The
  // drift inside each half matters little: a few rounds settle it.
  // The drift changes slowly and costs a few passes over the window: it is
  // refitted every few exchanges, the offset at every one.
  if (t_ref_ - first < options_.min_drift_span_ns) {
    slope_ = 0;
  } else if (++adds_since_drift_ >= options_.drift_every) {
    adds_since_drift_ = 0;
    const int64_t mid = first + (t_ref_ - first) / 2;
    const int64_t m1 = first + (mid - first) / 2;
    const int64_t m2 = mid + (end - mid) / 2;
    for (int round = 0; round < 3; ++round) {
      double u1, l1, u2, l2;
      Room(slope_, m1, first, mid, u1, l1);
      Room(slope_, m2, mid, end, u2, l2);
      if (!std::isfinite(u1 + l1 + u2 + l2)) break;
      slope_ = std::clamp(
          0.5 * ((u2 + l2) - (u1 + l1)) / static_cast<double>(m2 - m1),
          -options_.max_drift, options_.max_drift);
    }
  }
  // Now: the middle of the room all the exchanges leave.
  double upper, lower;
  Room(slope_, t_ref_, first, end, upper, lower);
  intercept_ = 0.5 * (upper + lower);
  // Crossed bounds (a clock that changed rate within the window) are no
  // better known than by how far they cross.
  bound_ns_ = static_cast<int64_t>(std::llround(0.5 * std::abs(upper - lower)));
}

double ClockSync::OffsetAt(int64_t t_server_ns) const {
  return static_cast<double>(base_) + intercept_ +
         slope_ * static_cast<double>(t_server_ns - t_ref_);
}

int64_t ClockSync::ClientToServer(int64_t t_client_ns) const {
  // t_server = t_client - (offset at t_ref + drift (t_server - t_ref)),
  // solved exactly: a client clock seconds to hours off must not turn a
  // small drift error into a large time error.
  const double d =
      static_cast<double>(t_client_ns - base_ - t_ref_) - intercept_;
  return t_ref_ + static_cast<int64_t>(std::llround(d / (1 + slope_)));
}

}  // namespace trimo
