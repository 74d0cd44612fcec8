#include "trimo/kinematics/gait.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace trimo {
namespace {

using J = JointType;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A signal of 3-D points, NaN where missing.
using Track = std::vector<Eigen::Vector3d>;

Eigen::Vector3d Missing() { return Eigen::Vector3d::Constant(kNan); }

Track TrackOf(std::span<const SkeletonSample> frames, J joint) {
  Track out(frames.size(), Missing());
  for (size_t i = 0; i < frames.size(); ++i) {
    const JointSample& s = frames[i][Index(joint)];
    if (s.valid && s.position.allFinite()) out[i] = s.position;
  }
  return out;
}

// Fills runs of up to `max_gap` missing samples linearly.
void FillGaps(Track* track, size_t max_gap) {
  Track& t = *track;
  size_t last = std::numeric_limits<size_t>::max();
  for (size_t i = 0; i < t.size(); ++i) {
    if (!t[i].allFinite()) continue;
    if (last != std::numeric_limits<size_t>::max() && i - last > 1 &&
        i - last - 1 <= max_gap) {
      for (size_t k = last + 1; k < i; ++k) {
        const double f =
            static_cast<double>(k - last) / static_cast<double>(i - last);
        t[k] = (1 - f) * t[last] + f * t[i];
      }
    }
    last = i;
  }
}

// Centred moving average over 2 * half + 1 samples (NaN if any is).
std::vector<double> Smooth(const std::vector<double>& x, size_t half) {
  std::vector<double> out(x.size(), kNan);
  for (size_t i = half; i + half < x.size(); ++i) {
    double sum = 0;
    for (size_t k = i - half; k <= i + half; ++k) sum += x[k];
    out[i] = sum / static_cast<double>(2 * half + 1);
  }
  return out;
}

// x (a number or a point per time of `t`, increasing) at time `at`,
// linear between samples, held beyond the ends.
template <typename Value>
Value Lerp(std::span<const double> t, const std::vector<Value>& x, double at) {
  const auto it = std::lower_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return x.front();
  if (it == t.end()) return x.back();
  const auto k = static_cast<size_t>(it - t.begin());
  const double f = (at - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - f) * x[k - 1] + f * x[k];
}

// Local extremes of `x` (maxima, or minima with `minimum`) that are the
// extreme of their +-window, at sample times refined by a parabola.
std::vector<double> Extremes(std::span<const double> t,
                             const std::vector<double>& x, size_t window,
                             const std::vector<bool>& walking, bool minimum) {
  std::vector<double> out;
  const double sign = minimum ? -1 : 1;
  for (size_t i = std::max<size_t>(window, 1);
       i + window < x.size() && i + 1 < x.size(); ++i) {
    if (!walking[i] || !std::isfinite(x[i])) continue;
    bool extreme = true;
    for (size_t k = i - window; k <= i + window && extreme; ++k) {
      if (k == i) continue;
      // A gap, a more extreme sample, or an equal one before (a plateau
      // counts once, at its start) and i is not the extreme.
      if (!std::isfinite(x[k]) || sign * x[k] > sign * x[i] ||
          (k < i && sign * x[k] == sign * x[i]))
        extreme = false;
    }
    if (!extreme) continue;
    const double a = x[i - 1], b = x[i], c = x[i + 1];
    const double denominator = a - 2 * b + c;
    double shift = denominator != 0 ? 0.5 * (a - c) / denominator : 0;
    shift = std::clamp(shift, -0.5, 0.5);
    const double dt = shift >= 0 ? t[i + 1] - t[i] : t[i] - t[i - 1];
    out.push_back(t[i] + shift * dt);
  }
  return out;
}

Eigen::Vector3d Horizontal(Eigen::Vector3d v) {
  v.y() = 0;
  return v;
}

}  // namespace

std::string_view BodySideName(BodySide side) {
  return side == BodySide::kLeft ? "left" : "right";
}

Status GaitOptions::Check() const {
  if (!(min_speed_mps > 0))
    return InvalidArgumentError("gait: min_speed_mps must be positive");
  if (!(smoothing_s >= 0))
    return InvalidArgumentError("gait: smoothing_s must be 0 or more");
  if (!(min_stride_s > 0) || !(max_stride_s > min_stride_s))
    return InvalidArgumentError("gait: need 0 < min_stride_s < max_stride_s");
  return Status::Ok();
}

StatusOr<GaitAnalysis> AnalyseGait(std::span<const double> t_s,
                                   std::span<const SkeletonSample> frames,
                                   const CoordinateTrack* coordinates,
                                   const GaitOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  const size_t n = frames.size();
  if (t_s.size() != n)
    return InvalidArgumentError("gait: times and frames differ in count");
  if (n < 10) return InvalidArgumentError("gait: fewer than 10 frames");
  const double duration = t_s.back() - t_s.front();
  if (!(duration > 0))
    return InvalidArgumentError("gait: times do not increase");
  const double dt = duration / static_cast<double>(n - 1);
  auto samples = [&](double seconds) {
    return static_cast<size_t>(std::max(1.0, std::round(seconds / dt)));
  };

  Track pelvis = TrackOf(frames, J::kSpineBase);
  // Where the pelvis faces: up x (right hip - left hip).
  Track facing(n, Missing());
  {
    const Track left = TrackOf(frames, J::kHipLeft);
    const Track right = TrackOf(frames, J::kHipRight);
    for (size_t i = 0; i < n; ++i) {
      if (left[i].allFinite() && right[i].allFinite()) {
        pelvis[i] = 0.5 * (left[i] + right[i]);
        facing[i] = Eigen::Vector3d::UnitY().cross(right[i] - left[i]);
      }
    }
  }
  const size_t max_gap = samples(0.2);
  FillGaps(&pelvis, max_gap);
  struct Foot {
    BodySide side;
    Track ankle, toe;
  };
  std::array<Foot, 2> feet = {
      Foot{BodySide::kLeft, TrackOf(frames, J::kAnkleLeft),
           TrackOf(frames, J::kFootLeft)},
      Foot{BodySide::kRight, TrackOf(frames, J::kAnkleRight),
           TrackOf(frames, J::kFootRight)}};
  for (Foot& f : feet) {
    FillGaps(&f.ankle, max_gap);
    FillGaps(&f.toe, max_gap);
  }

  // The direction of travel: the pelvis's horizontal velocity over a
  // quarter of a second either side.
  const size_t k = samples(0.25);
  std::vector<Eigen::Vector3d> direction(n, Missing());
  std::vector<bool> walking(n, false);
  for (size_t i = k; i + k < n; ++i) {
    const Eigen::Vector3d v =
        Horizontal(pelvis[i + k] - pelvis[i - k]) / (t_s[i + k] - t_s[i - k]);
    if (!v.allFinite()) continue;
    // Walking is moving the way one faces: stepping backward (or a
    // recording played backward) has its events the other way round.
    walking[i] = v.norm() >= options.min_speed_mps &&
                 (!facing[i].allFinite() || v.dot(facing[i]) > 0);
    if (walking[i]) direction[i] = v.normalized();
  }
  const size_t half = samples(options.smoothing_s) / 2;
  const size_t window = samples(0.25);

  GaitAnalysis out;
  std::array<std::vector<double>, 2> strikes;
  std::array<std::vector<double>, 2> toe_offs;
  for (size_t s = 0; s < 2; ++s) {
    std::vector<double> heel(n, kNan), toe(n, kNan);
    for (size_t i = 0; i < n; ++i) {
      if (!walking[i]) continue;
      heel[i] = Horizontal(feet[s].ankle[i] - pelvis[i]).dot(direction[i]);
      toe[i] = Horizontal(feet[s].toe[i] - pelvis[i]).dot(direction[i]);
    }
    strikes[s] =
        Extremes(t_s, Smooth(heel, half), window, walking, /*minimum=*/false);
    toe_offs[s] =
        Extremes(t_s, Smooth(toe, half), window, walking, /*minimum=*/true);
    for (double t : strikes[s]) out.events.push_back({t, feet[s].side, true});
    for (double t : toe_offs[s]) out.events.push_back({t, feet[s].side, false});
  }
  std::sort(
      out.events.begin(), out.events.end(),
      [](const GaitEvent& a, const GaitEvent& b) { return a.t_s < b.t_s; });

  auto walking_between = [&](double a, double b) {
    for (size_t i = 0; i < n; ++i) {
      if (t_s[i] >= a && t_s[i] <= b && !walking[i]) return false;
    }
    return true;
  };
  auto direction_at = [&](double t) {
    const auto it = std::lower_bound(t_s.begin(), t_s.end(), t);
    const auto i = static_cast<size_t>(
        std::min<ptrdiff_t>(it - t_s.begin(), static_cast<ptrdiff_t>(n) - 1));
    return direction[i];
  };
  for (size_t s = 0; s < 2; ++s) {
    const Foot& foot = feet[s];
    const Foot& other = feet[1 - s];
    for (size_t e = 0; e + 1 < strikes[s].size(); ++e) {
      Stride stride;
      stride.side = foot.side;
      stride.start_s = strikes[s][e];
      stride.end_s = strikes[s][e + 1];
      if (stride.Duration() < options.min_stride_s ||
          stride.Duration() > options.max_stride_s ||
          !walking_between(stride.start_s, stride.end_s))
        continue;
      for (double t : toe_offs[s]) {
        if (t > stride.start_s && t < stride.end_s) {
          stride.toe_off_s = t;
          break;
        }
      }
      const Eigen::Vector3d a = Lerp(t_s, foot.ankle, stride.start_s);
      const Eigen::Vector3d b = Lerp(t_s, foot.ankle, stride.end_s);
      stride.length_m = Horizontal(b - a).norm();
      const Eigen::Vector3d d = direction_at(stride.start_s);
      stride.step_length_m =
          Horizontal(a - Lerp(t_s, other.ankle, stride.start_s)).dot(d);
      if (!std::isfinite(stride.length_m) ||
          !std::isfinite(stride.step_length_m))
        continue;
      out.strides.push_back(stride);
    }
  }
  std::sort(
      out.strides.begin(), out.strides.end(),
      [](const Stride& a, const Stride& b) { return a.start_s < b.start_s; });
  if (out.strides.size() < 2) {
    return InvalidArgumentError(fmt::format(
        "gait: {} stride{} of walking found, at least 2 are needed (walking "
        "faster than {} m/s, strides of {}-{} s)",
        out.strides.size(), out.strides.size() == 1 ? "" : "s",
        options.min_speed_mps, options.min_stride_s, options.max_stride_s));
  }
  GaitParameters& p = out.parameters;
  p.strides = static_cast<int>(out.strides.size());
  int stance_n = 0;
  for (const Stride& s : out.strides) {
    p.stride_time_s += s.Duration();
    p.stride_length_m += s.length_m;
    p.step_length_m += s.step_length_m;
    p.walking_speed_mps += s.length_m / s.Duration();
    if (s.toe_off_s >= 0) {
      p.stance_share += (s.toe_off_s - s.start_s) / s.Duration();
      ++stance_n;
    }
  }
  const auto count = static_cast<double>(p.strides);
  p.stride_time_s /= count;
  p.stride_length_m /= count;
  p.step_length_m /= count;
  p.walking_speed_mps /= count;
  if (stance_n) p.stance_share /= stance_n;
  p.cadence_steps_per_min = 120 / p.stride_time_s;

  if (coordinates && coordinates->t_s.size() >= 2) {
    const std::vector<double>& ct = coordinates->t_s;
    struct Curve {
      Coordinate left, right;
    };
    for (const Curve& c :
         {Curve{Coordinate::kHipFlexionL, Coordinate::kHipFlexionR},
          Curve{Coordinate::kKneeAngleL, Coordinate::kKneeAngleR},
          Curve{Coordinate::kAnkleAngleL, Coordinate::kAnkleAngleR}}) {
      for (BodySide side : {BodySide::kLeft, BodySide::kRight}) {
        const Coordinate coordinate =
            side == BodySide::kLeft ? c.left : c.right;
        std::vector<double> values;
        values.reserve(ct.size());
        for (const Coordinates& q : coordinates->q)
          values.push_back(DisplayValue(coordinate, q[Index(coordinate)]));
        CycleCurve curve;
        curve.coordinate = coordinate;
        curve.side = side;
        std::array<double, kCyclePoints> sum{}, sum2{};
        for (const Stride& s : out.strides) {
          if (s.side != side || s.start_s < ct.front() || s.end_s > ct.back())
            continue;
          // A stride the coordinates do not cover without a gap is left
          // out.
          const auto first = std::lower_bound(ct.begin(), ct.end(), s.start_s);
          const auto last = std::upper_bound(ct.begin(), ct.end(), s.end_s);
          bool covered = true;
          for (auto it = first; it != last && it + 1 != ct.end(); ++it) {
            if (*(it + 1) - *it > 0.1) covered = false;
          }
          if (!covered) continue;
          for (int i = 0; i < kCyclePoints; ++i) {
            const double at = s.start_s + s.Duration() * i / (kCyclePoints - 1);
            const double v = Lerp(ct, values, at);
            sum[i] += v;
            sum2[i] += v * v;
          }
          ++curve.strides;
        }
        if (curve.strides == 0) continue;
        for (int i = 0; i < kCyclePoints; ++i) {
          curve.mean_deg[i] = sum[i] / curve.strides;
          curve.std_deg[i] = std::sqrt(std::max(
              0.0,
              sum2[i] / curve.strides - curve.mean_deg[i] * curve.mean_deg[i]));
        }
        out.curves.push_back(curve);
      }
    }
  }
  return out;
}

}  // namespace trimo
