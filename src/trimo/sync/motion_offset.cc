#include "trimo/sync/motion_offset.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "trimo/util/option_check.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

// A signal on a regular grid, each channel scaled to mean 0 and standard
// deviation 1 over its samples; NaN where it has none.
struct GridSignal {
  double t0_s = 0;
  double hz = 0;
  std::vector<std::array<double, kMotionChannels>> v;
};

void Standardise(GridSignal* g) {
  for (int c = 0; c < kMotionChannels; ++c) {
    double sum = 0, sum2 = 0;
    size_t n = 0;
    for (const auto& x : g->v) {
      if (std::isnan(x[c])) continue;
      sum += x[c];
      sum2 += x[c] * x[c];
      ++n;
    }
    const double mean = n ? sum / static_cast<double>(n) : 0;
    const double var = n ? sum2 / static_cast<double>(n) - mean * mean : 0;
    const double scale = var > 1e-12 ? 1 / std::sqrt(var) : 0;
    for (auto& x : g->v) {
      if (std::isnan(x[c])) continue;
      // A constant channel tells nothing: left out.
      x[c] = scale > 0 ? (x[c] - mean) * scale : std::nan("");
    }
  }
}

GridSignal Resample(const MotionSignal& s, double grid_hz) {
  GridSignal g;
  g.hz = grid_hz;
  if (s.t_s.size() < 2) return g;
  g.t0_s = s.t_s.front();
  const auto n = static_cast<size_t>(
                     std::floor((s.t_s.back() - s.t_s.front()) * grid_hz)) +
                 1;
  std::array<double, kMotionChannels> none;
  none.fill(std::nan(""));
  g.v.assign(n, none);
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = g.t0_s + static_cast<double>(i) / grid_hz;
    while (k + 2 < s.t_s.size() && s.t_s[k + 1] <= t) ++k;
    const double a = s.t_s[k], b = s.t_s[k + 1];
    if (b - a > kMaxMotionGapS || t < a || t > b) continue;
    const double u = (t - a) / (b - a);
    for (int c = 0; c < kMotionChannels; ++c)
      g.v[i][c] = (1 - u) * s.value[k][c] + u * s.value[k + 1][c];
  }
  Standardise(&g);
  return g;
}

// The same signal on a grid `factor` times coarser, each sample the mean
// of the fine ones in its step.
GridSignal Coarsen(const GridSignal& fine, long factor) {
  GridSignal g;
  g.t0_s = fine.t0_s;
  g.hz = fine.hz / static_cast<double>(factor);
  const size_t n = fine.v.size() / static_cast<size_t>(factor);
  g.v.resize(n);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < kMotionChannels; ++c) {
      double sum = 0;
      int count = 0;
      for (long k = 0; k < factor; ++k) {
        const double x =
            fine.v[i * static_cast<size_t>(factor) + static_cast<size_t>(k)][c];
        if (std::isnan(x)) continue;
        sum += x;
        ++count;
      }
      g.v[i][c] = count ? sum / count : std::nan("");
    }
  }
  return g;
}

// A channel seen by both for fewer grid steps says nothing.
constexpr size_t kMinChannelSteps = 30;

struct Correlation {
  double r = std::nan("");
  size_t n = 0;  // grid steps with at least one channel in both
  // How much the overlap says: Fisher's z of r times the square root of
  // the overlap. An offset that pairs a looping motion's laps leaves less
  // overlap than the true one, and so less evidence at the same r.
  double evidence = std::nan("");
};

// The correlation of ref[i] and other[i - lag] over indices [lo, hi) of
// ref: per channel over the steps both have it, then averaged over the
// channels (each alike: the channels a view sees well differ by view).
Correlation CorrelateAt(const GridSignal& ref, const GridSignal& other,
                        long lag, size_t lo, size_t hi) {
  std::array<double, kMotionChannels> sx{}, sy{}, sxx{}, syy{}, sxy{};
  std::array<size_t, kMotionChannels> n{};
  size_t steps = 0;
  for (size_t i = lo; i < hi; ++i) {
    const long j = static_cast<long>(i) - lag;
    if (j < 0 || j >= static_cast<long>(other.v.size())) continue;
    const auto& x = ref.v[i];
    const auto& y = other.v[static_cast<size_t>(j)];
    bool any = false;
    for (int c = 0; c < kMotionChannels; ++c) {
      if (std::isnan(x[c]) || std::isnan(y[c])) continue;
      sx[c] += x[c];
      sy[c] += y[c];
      sxx[c] += x[c] * x[c];
      syy[c] += y[c] * y[c];
      sxy[c] += x[c] * y[c];
      ++n[c];
      any = true;
    }
    steps += any;
  }
  Correlation out;
  out.n = steps;
  double weighted = 0, weight = 0;
  for (int c = 0; c < kMotionChannels; ++c) {
    if (n[c] < kMinChannelSteps) continue;
    const double dn = static_cast<double>(n[c]);
    const double vx = sxx[c] - sx[c] * sx[c] / dn;
    const double vy = syy[c] - sy[c] * sy[c] / dn;
    if (vx <= 0 || vy <= 0) continue;
    weighted += (sxy[c] - sx[c] * sy[c] / dn) / std::sqrt(vx * vy);
    weight += 1;
  }
  if (weight > 0) {
    out.r = weighted / weight;
    out.evidence = std::atanh(std::clamp(out.r, -0.999, 0.999)) *
                   std::sqrt(static_cast<double>(steps) / ref.hz);
  }
  return out;
}

// The peak's position between grid steps, by the parabola through it and
// its neighbours.
double RefinePeak(double left, double mid, double right) {
  const double denom = left - 2 * mid + right;
  if (!(std::abs(denom) > 1e-12)) return 0;
  return std::clamp(0.5 * (left - right) / denom, -0.5, 0.5);
}

double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// The joints whose mean moves as the body does.
constexpr JointType kTrunkJoints[] = {
    JointType::kSpineBase, JointType::kSpineMid, JointType::kSpineShoulder,
    JointType::kHipLeft, JointType::kHipRight};

}  // namespace

MotionSignal MotionSignalOf(const std::vector<BodyFrame>& frames) {
  MotionSignal s;
  // Inferred joints too: which joints a tracker infers differs from view
  // to view, and a measure that drops them is missing most of the time.
  auto tracked = [](const Body& b, JointType j) {
    return b.joints[j].state != TrackingState::kNotTracked;
  };
  auto at = [](const Body& b, JointType j) -> const Eigen::Vector3d& {
    return b.joints[j].position_in_sensor;
  };
  auto distance = [&](const Body& b, JointType x, JointType y) {
    return tracked(b, x) && tracked(b, y) ? (at(b, x) - at(b, y)).norm()
                                          : std::nan("");
  };
  const auto baseline_ns = SecondsToNanos(kMotionBaselineS);
  size_t back = 0;  // the first frame at most the baseline before this one
  for (size_t i = 0; i < frames.size(); ++i) {
    const BodyFrame& f = frames[i];
    while (back < i && frames[back].t_client_ns < f.t_client_ns - baseline_ns)
      ++back;
    const BodyFrame* before = back < i ? &frames[back] : nullptr;
    if (before &&
        NanosToSeconds(f.t_client_ns - before->t_client_ns) > kMaxMotionGapS)
      before = nullptr;
    std::array<double, kMotionChannels> sum{};
    std::array<int, kMotionChannels> n{};
    auto add = [&](int c, double x) {
      if (std::isnan(x)) return;
      sum[static_cast<size_t>(c)] += x;
      ++n[static_cast<size_t>(c)];
    };
    for (const Body& b : f.bodies) {
      const Body* old = nullptr;
      if (before) {
        for (const Body& o : before->bodies)
          if (o.tracking_id == b.tracking_id) old = &o;
      }
      if (old) {
        const double dt = NanosToSeconds(f.t_client_ns - before->t_client_ns);
        // The trunk's: a mean over whichever joints a view has would
        // change with the set (the hands move faster than the hips).
        bool all = dt > 0;
        Eigen::Vector3d move = Eigen::Vector3d::Zero();
        for (JointType j : kTrunkJoints) {
          all = all && tracked(b, j) && tracked(*old, j);
          move += at(b, j) - at(*old, j);
        }
        if (all) add(0, move.norm() / (dt * std::size(kTrunkJoints)));
      }
      add(1, distance(b, JointType::kWristLeft, JointType::kWristRight));
      add(2, distance(b, JointType::kAnkleLeft, JointType::kAnkleRight));
      add(3, distance(b, JointType::kWristLeft, JointType::kHipLeft) +
                 distance(b, JointType::kWristRight, JointType::kHipRight));
      if (tracked(b, JointType::kHead) && tracked(b, JointType::kAnkleLeft) &&
          tracked(b, JointType::kAnkleRight)) {
        add(4, (at(b, JointType::kHead) - 0.5 * (at(b, JointType::kAnkleLeft) +
                                                 at(b, JointType::kAnkleRight)))
                   .norm());
      }
    }
    std::array<double, kMotionChannels> v;
    for (size_t c = 0; c + 1 < v.size(); ++c)
      v[c] = n[c] ? sum[c] / n[c] : std::nan("");
    v[kMotionChannels - 1] = static_cast<double>(f.bodies.size());
    s.t_s.push_back(NanosToSeconds(f.t_client_ns));
    s.value.push_back(v);
  }
  return s;
}

Status MotionOffsetOptions::Check() const {
  TRIMO_RETURN_IF_ERROR(
      CheckOption("grid_hz", grid_hz, OptionRange::Within(1, 10000)));
  TRIMO_RETURN_IF_ERROR(
      CheckOption("max_offset_s", max_offset_s, OptionRange::Within(0, 1e6)));
  TRIMO_RETURN_IF_ERROR(CheckOption("min_overlap_s", min_overlap_s,
                                    OptionRange::Within(0.5, 1e6)));
  TRIMO_RETURN_IF_ERROR(CheckOption("min_overlap_share", min_overlap_share,
                                    OptionRange::Within(0, 1)));
  TRIMO_RETURN_IF_ERROR(CheckOption("min_correlation", min_correlation,
                                    OptionRange::Within(0, 1)));
  TRIMO_RETURN_IF_ERROR(CheckOption("max_rival_ratio", max_rival_ratio,
                                    OptionRange::Within(0, 1)));
  TRIMO_RETURN_IF_ERROR(CheckOption("rival_distance_s", rival_distance_s,
                                    OptionRange::Within(0.05, 60)));
  return CheckOption("min_speed_std", min_speed_std,
                     OptionRange::Within(0, 10));
}

StatusOr<MotionOffset> EstimateMotionOffset(
    const MotionSignal& reference, const MotionSignal& other,
    const MotionOffsetOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  for (const MotionSignal* s : {&reference, &other}) {
    std::vector<double> speeds;
    for (const auto& v : s->value)
      if (!std::isnan(v[0])) speeds.push_back(v[0]);
    if (speeds.size() < 10 || StdDev(speeds) < options.min_speed_std) {
      return FailedPreconditionError(fmt::format(
          "{} sees too little motion to tell the clock offset ({} moving "
          "frames, speed spread {:.3f} m/s): record someone moving",
          s == &reference ? "the reference" : "the other sensor", speeds.size(),
          StdDev(speeds)));
    }
  }
  // The whole range on a coarse grid; then the best peak on the fine one.
  constexpr long kCoarse = 8;
  const GridSignal ref = Resample(reference, options.grid_hz);
  const GridSignal oth = Resample(other, options.grid_hz);
  const GridSignal ref_c = Coarsen(ref, kCoarse);
  const GridSignal oth_c = Coarsen(oth, kCoarse);
  const double shorter_s =
      static_cast<double>(std::min(ref.v.size(), oth.v.size())) /
      options.grid_hz;
  const double need_s =
      std::max(options.min_overlap_s, options.min_overlap_share * shorter_s);
  // A lag L pairs ref[i] with other[i - L]: reference time ref.t0 + i / hz
  // is other time oth.t0 + (i - L) / hz, so offset = base + L / hz.
  const double base_s = ref.t0_s - oth.t0_s;
  auto scan = [&](const GridSignal& r, const GridSignal& o, long from,
                  long to) {
    std::vector<std::pair<long, Correlation>> out;
    const auto need_steps = static_cast<long>(need_s * r.hz);
    for (long lag = from; lag <= to; ++lag) {
      const double offset_s = base_s + static_cast<double>(lag) / r.hz;
      if (std::abs(offset_s) > options.max_offset_s) continue;
      const long lo = std::max(0L, lag);
      const long hi = std::min(static_cast<long>(r.v.size()),
                               static_cast<long>(o.v.size()) + lag);
      if (hi - lo < need_steps) continue;
      Correlation c = CorrelateAt(r, o, lag, static_cast<size_t>(lo),
                                  static_cast<size_t>(hi));
      // Gaps may leave less than half the overlap seen by both.
      if (static_cast<long>(c.n) * 2 < need_steps)
        c.r = c.evidence = std::nan("");
      out.emplace_back(lag, c);
    }
    return out;
  };
  auto best_of = [](const std::vector<std::pair<long, Correlation>>& v) {
    size_t best = v.size();
    for (size_t i = 0; i < v.size(); ++i) {
      if (std::isnan(v[i].second.evidence)) continue;
      if (best == v.size() || v[i].second.evidence > v[best].second.evidence)
        best = i;
    }
    return best;
  };
  const auto coarse = scan(ref_c, oth_c, -static_cast<long>(oth_c.v.size()),
                           static_cast<long>(ref_c.v.size()));
  const size_t cb = best_of(coarse);
  if (cb == coarse.size()) {
    return FailedPreconditionError(fmt::format(
        "the two sensors' frames cannot overlap by {:.1f} s within an offset "
        "of {:.0f} s: do the files cover the same session?",
        need_s, options.max_offset_s));
  }
  MotionOffset out;
  // The rival: the other peak (a local maximum) away from the best with
  // the most evidence.
  const auto rival_steps =
      static_cast<long>(options.rival_distance_s * ref_c.hz);
  double rival_evidence = 0;
  for (size_t i = 1; i + 1 < coarse.size(); ++i) {
    const double e = coarse[i].second.evidence;
    if (std::isnan(e) ||
        std::abs(coarse[i].first - coarse[cb].first) <= rival_steps)
      continue;
    const double left = coarse[i - 1].second.evidence;
    const double right = coarse[i + 1].second.evidence;
    if ((std::isnan(left) || e >= left) && (std::isnan(right) || e >= right) &&
        e > rival_evidence) {
      rival_evidence = e;
      out.rival_correlation = coarse[i].second.r;
    }
  }
  const double best_evidence = coarse[cb].second.evidence;
  const long centre = coarse[cb].first * kCoarse;
  const auto fine = scan(ref, oth, centre - 2 * kCoarse, centre + 2 * kCoarse);
  const size_t best = best_of(fine);
  if (best == fine.size())
    return InternalError(
        "the motion's correlation peak vanished on the "
        "fine grid");
  out.correlation = fine[best].second.r;
  double frac = 0;
  if (best > 0 && best + 1 < fine.size() &&
      !std::isnan(fine[best - 1].second.r) &&
      !std::isnan(fine[best + 1].second.r)) {
    frac = RefinePeak(fine[best - 1].second.r, out.correlation,
                      fine[best + 1].second.r);
  }
  const long lag = fine[best].first;
  const double offset_s =
      base_s + (static_cast<double>(lag) + frac) / options.grid_hz;
  out.offset_ns = SecondsToNanos(offset_s);
  out.overlap_s = static_cast<double>(fine[best].second.n) / options.grid_hz;
  const bool repeats =
      rival_evidence >= options.max_rival_ratio * best_evidence;
  if (out.correlation < options.min_correlation) {
    // A weak match that repeats is most often one motion done over and
    // over, seen through trackers' errors: say both.
    return FailedPreconditionError(
        repeats
            ? fmt::format(
                  "the sensors' motion matches weakly (best correlation "
                  "{:.2f} at {:+.3f} s, at least {:.2f} needed) and "
                  "repeats ({:.2f} elsewhere): if they see the same "
                  "people, record motion that changes (walking in and "
                  "out of view, say)",
                  out.correlation, offset_s, options.min_correlation,
                  out.rival_correlation)
            : fmt::format("the sensors' motion does not match at any "
                          "offset (best correlation {:.2f} at {:+.3f} s, "
                          "at least {:.2f} needed): do they see the "
                          "same people?",
                          out.correlation, offset_s, options.min_correlation));
  }
  if (repeats) {
    return FailedPreconditionError(fmt::format(
        "the motion repeats, so several clock offsets fit about as well "
        "(correlation {:.2f} at {:+.3f} s, {:.2f} elsewhere): record motion "
        "that changes (walking in and out of view, say)",
        out.correlation, offset_s, out.rival_correlation));
  }
  // The uncertainty: each part of the overlap on its own, near the peak.
  const long lo = std::max(0L, lag);
  const long hi = std::min(static_cast<long>(ref.v.size()),
                           static_cast<long>(oth.v.size()) + lag);
  const int parts = std::clamp(
      static_cast<int>(static_cast<double>(hi - lo) / options.grid_hz / 10.0),
      2, 6);
  const auto reach = static_cast<long>(0.1 * options.grid_hz);
  std::vector<double> part_offsets;
  for (int p = 0; p < parts; ++p) {
    const auto plo = static_cast<size_t>(lo + (hi - lo) * p / parts);
    const auto phi = static_cast<size_t>(lo + (hi - lo) * (p + 1) / parts);
    std::vector<double> r;
    for (long l = lag - reach; l <= lag + reach; ++l)
      r.push_back(CorrelateAt(ref, oth, l, plo, phi).r);
    size_t k = r.size();
    for (size_t i = 0; i < r.size(); ++i)
      if (!std::isnan(r[i]) && (k == r.size() || r[i] > r[k])) k = i;
    if (k == r.size() || r[k] < options.min_correlation) continue;
    const double f = k > 0 && k + 1 < r.size() && !std::isnan(r[k - 1]) &&
                             !std::isnan(r[k + 1])
                         ? RefinePeak(r[k - 1], r[k], r[k + 1])
                         : 0;
    part_offsets.push_back(
        base_s + (static_cast<double>(lag - reach + static_cast<long>(k)) + f) /
                     options.grid_hz);
  }
  const double grid_floor_s = 1.0 / options.grid_hz / std::sqrt(12.0);
  const double spread_s =
      part_offsets.size() >= 2
          ? StdDev(part_offsets) /
                std::sqrt(static_cast<double>(part_offsets.size()))
          : 1.0 / options.grid_hz;
  out.uncertainty_ns = SecondsToNanos(std::max(grid_floor_s, spread_s));
  return out;
}

}  // namespace trimo
