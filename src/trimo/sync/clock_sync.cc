#include "trimo/sync/clock_sync.h"

#include <algorithm>
#include <cmath>

namespace trimo {

void ClockSync::Add(const SyncSample& s) {
  if (s.RoundTripNs() < 0) return;  // impossible: a clock stepped mid-exchange
  recent_.push_back(s);
  while (static_cast<int>(recent_.size()) > options_.filter_size)
    recent_.pop_front();
  const auto best =
      std::min_element(recent_.begin(), recent_.end(),
                       [](const SyncSample& a, const SyncSample& b) {
                         return a.RoundTripNs() < b.RoundTripNs();
                       });
  best_round_trip_ns_ = best->RoundTripNs();
  const int64_t t_mid =
      best->t1_server_ns + (best->t4_server_ns - best->t1_server_ns) / 2;
  // A jump: the newest exchange's offset is far from the line, again and
  // again (one slow exchange is not enough).
  if (points_.size() >= 4) {
    const int64_t t_new =
        s.t1_server_ns + (s.t4_server_ns - s.t1_server_ns) / 2;
    const double predicted = OffsetAt(t_new);
    // The exchange only bounds the offset to within half its round trip: a
    // slow exchange (a busy client or network) is no evidence of a jump.
    const double off = std::abs(static_cast<double>(s.OffsetNs()) - predicted) -
                       0.5 * static_cast<double>(s.RoundTripNs());
    if (off > static_cast<double>(options_.jump_threshold_ns)) {
      if (++off_line_ >= options_.jump_count) {
        ++jumps_;
        off_line_ = 0;
        points_.clear();
        recent_.clear();
        recent_.push_back(s);
        points_.push_back({t_new, static_cast<double>(s.OffsetNs()),
                           static_cast<double>(s.RoundTripNs())});
        Fit();
      }
      return;
    }
    off_line_ = 0;
  }
  if (points_.empty() || points_.back().t_server_ns != t_mid) {
    points_.push_back({t_mid, static_cast<double>(best->OffsetNs()),
                       static_cast<double>(best->RoundTripNs())});
    while (static_cast<int>(points_.size()) > options_.window)
      points_.pop_front();
  }
  Fit();
}

void ClockSync::Fit() {
  if (points_.empty()) return;
  t_ref_ = points_.back().t_server_ns;
  // Each point's offset is known to half its round trip: weighted least
  // squares, so the slow exchanges of a busy start do not bend the line
  // long after the fast ones arrive.
  auto weight = [](const Point& p) {
    const double bound = 0.5 * p.round_trip_ns + 50'000.0;
    return 1.0 / (bound * bound);
  };
  if (points_.size() < 4) {
    // Too few for a drift: the best point's offset.
    const Point* best = &points_.front();
    for (const Point& p : points_)
      if (p.round_trip_ns < best->round_trip_ns) best = &p;
    intercept_ = best->offset_ns;
    slope_ = 0;
    return;
  }
  double sw = 0, st = 0, so = 0, stt = 0, sto = 0;
  for (const Point& p : points_) {
    const double w = weight(p);
    const double t = static_cast<double>(p.t_server_ns - t_ref_);
    sw += w;
    st += w * t;
    so += w * p.offset_ns;
    stt += w * t * t;
    sto += w * t * p.offset_ns;
  }
  const double denom = sw * stt - st * st;
  slope_ = denom > 0 ? (sw * sto - st * so) / denom : 0;
  intercept_ = (so - slope_ * st) / sw;
}

double ClockSync::OffsetAt(int64_t t_server_ns) const {
  return intercept_ + slope_ * static_cast<double>(t_server_ns - t_ref_);
}

int64_t ClockSync::ClientToServer(int64_t t_client_ns) const {
  // t_server = t_client - offset(t_server); solve with one fixed-point
  // step (the drift is tiny).
  const double guess = static_cast<double>(t_client_ns) - OffsetAt(t_client_ns);
  return static_cast<int64_t>(
      std::llround(static_cast<double>(t_client_ns) -
                   OffsetAt(static_cast<int64_t>(guess))));
}

}  // namespace trimo
