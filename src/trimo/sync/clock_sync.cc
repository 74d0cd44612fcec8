#include "trimo/sync/clock_sync.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "trimo/util/option_check.h"

namespace trimo {

Status ClockSync::Options::Check() const {
  return CheckOptions({
      {"window", static_cast<double>(window), OptionRange::AtLeast(2)},
      {"window_ns", static_cast<double>(window_ns), OptionRange::Positive()},
      {"min_drift_span_ns", static_cast<double>(min_drift_span_ns),
       OptionRange::NotNegative()},
      {"max_drift", max_drift, {0, 0.1, false, true}},
      {"jump_threshold_ns", static_cast<double>(jump_threshold_ns),
       OptionRange::Positive()},
      {"jump_count", static_cast<double>(jump_count), OptionRange::AtLeast(1)},
  });
}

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

namespace {

// A bound on the offset line: at time first (ns from the newest exchange)
// the line is at most (upper) or at least (lower) second (ns from base_).
using BoundPoint = std::pair<double, double>;

double Turn(const BoundPoint& o, const BoundPoint& a, const BoundPoint& b) {
  return (a.first - o.first) * (b.second - o.second) -
         (a.second - o.second) * (b.first - o.first);
}

// Only the corners of the convex hull can bind a line: the lower hull of
// the upper bounds, the upper hull of the lower bounds.
void Hull(std::vector<BoundPoint>& p, bool lower) {
  // Exchanges are answered in order, so this is almost never needed.
  if (!std::is_sorted(p.begin(), p.end())) std::sort(p.begin(), p.end());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && (lower ? Turn(p[k - 2], p[k - 1], p[i]) <= 0
                            : Turn(p[k - 2], p[k - 1], p[i]) >= 0))
      --k;
    p[k++] = p[i];
  }
  p.resize(k);
}

}  // namespace

double ClockSync::LowestUpper(double b) const {
  double u = std::numeric_limits<double>::infinity();
  for (const auto& [x, y] : upper_) u = std::min(u, y - b * x);
  return u;
}

double ClockSync::HighestLower(double b) const {
  double l = -std::numeric_limits<double>::infinity();
  for (const auto& [x, y] : lower_) l = std::max(l, y - b * x);
  return l;
}

void ClockSync::Fit() {
  if (samples_.empty()) return;
  t_ref_ = samples_.back().t4_server_ns;
  base_ = samples_.back().OffsetNs();
  // theta <= T2 - T1 at T1 (the request took >= 0 to arrive) and
  // theta >= T3 - T4 at T4 (so did the reply).
  upper_.clear();
  lower_.clear();
  int64_t first = t_ref_;
  for (const SyncSample& s : samples_) {
    upper_.push_back(
        {static_cast<double>(s.t1_server_ns - t_ref_),
         static_cast<double>(s.t2_client_ns - s.t1_server_ns - base_)});
    lower_.push_back(
        {static_cast<double>(s.t4_server_ns - t_ref_),
         static_cast<double>(s.t3_client_ns - s.t4_server_ns - base_)});
    first = std::min(first, s.t1_server_ns);
  }
  Hull(upper_, true);
  Hull(lower_, false);
  // The room a line of slope b has now; concave in b, since the lowest
  // upper bound is concave and the highest lower bound convex.
  auto room = [this](double b) { return LowestUpper(b) - HighestLower(b); };
  const double max_b = options_.max_drift;
  // The drift: the line with the most room, deepest inside every
  // exchange's bounds (golden-section search). Until the exchanges span
  // long enough to tell, no drift.
  double b = 0;
  if (t_ref_ - first >= options_.min_drift_span_ns) {
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double lo = -max_b, hi = max_b;
    double c = hi - g * (hi - lo), d = lo + g * (hi - lo);
    double rc = room(c), rd = room(d);
    for (int i = 0; i < 48; ++i) {
      if (rc < rd) {
        lo = c;
        c = d;
        rc = rd;
        d = lo + g * (hi - lo);
        rd = room(d);
      } else {
        hi = d;
        d = c;
        rd = rc;
        c = hi - g * (hi - lo);
        rc = room(c);
      }
    }
    b = 0.5 * (lo + hi);
  }
  slope_ = b;
  const double upper = LowestUpper(b), lower = HighestLower(b);
  intercept_ = 0.5 * (upper + lower);
  if (upper < lower) {
    // Crossed bounds (a clock that changed rate within the window) are no
    // better known than by how far they cross.
    bound_ns_ = static_cast<int64_t>(std::llround(0.5 * (lower - upper)));
    return;
  }
  // The true line is one of those that keep to every bound, so the error
  // now is at most how far the others reach. Both bounds rise with b (every
  // exchange lies in the past), so the highest offset comes with the
  // steepest line that still has room, the lowest with the flattest.
  auto last_with_room = [&](double from, double to) {
    if (room(to) >= 0) return to;
    for (int i = 0; i < 48; ++i) {
      const double mid = 0.5 * (from + to);
      (room(mid) >= 0 ? from : to) = mid;
    }
    return from;
  };
  const double b_hi = last_with_room(b, max_b);
  const double b_lo = last_with_room(b, -max_b);
  const double reach =
      std::max(LowestUpper(b_hi) - intercept_, intercept_ - HighestLower(b_lo));
  bound_ns_ = static_cast<int64_t>(std::ceil(reach));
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

int64_t ClockSync::ServerToClient(int64_t t_server_ns) const {
  const double d =
      static_cast<double>(t_server_ns - t_ref_) * (1 + slope_) + intercept_;
  return base_ + t_ref_ + static_cast<int64_t>(std::llround(d));
}

}  // namespace trimo
