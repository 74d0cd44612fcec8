#include "trimo/skeleton/tracker_bias.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "trimo/geometry/rigid3.h"
#include "trimo/util/quantile.h"

namespace trimo {
namespace {

double Degrees(double rad) { return rad * 180 / M_PI; }

double RotationAngle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

std::vector<double> Unwrapped(std::span<const double> angles) {
  std::vector<double> out(angles.begin(), angles.end());
  for (size_t k = 1; k < out.size(); ++k) {
    out[k] = out[k - 1] + std::remainder(angles[k] - angles[k - 1], 2 * M_PI);
  }
  return out;
}

double Range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

// The first lag (in samples, interpolated) at which the normalised
// autocorrelation of the vectors `x` (where `present`), their mean
// removed, falls below 1/e: sum of e(k) . e(k + lag) over the sum of
// |e(k)|^2 of the same pairs. The longest lag tried if it never does.
double AutocorrelationLag(const std::vector<Eigen::Vector3d>& x,
                          const std::vector<bool>& present, int max_lag) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int64_t n = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    if (!present[k]) continue;
    sum += x[k];
    ++n;
  }
  if (n < 2) return 0;
  const Eigen::Vector3d mean = sum / static_cast<double>(n);
  auto correlation = [&](int lag) {
    double num = 0, den_a = 0, den_b = 0;
    for (size_t k = 0; k + static_cast<size_t>(lag) < x.size(); ++k) {
      const size_t m = k + static_cast<size_t>(lag);
      if (!present[k] || !present[m]) continue;
      const Eigen::Vector3d a = x[k] - mean, b = x[m] - mean;
      num += a.dot(b);
      den_a += a.squaredNorm();
      den_b += b.squaredNorm();
    }
    return den_a > 0 && den_b > 0 ? num / std::sqrt(den_a * den_b) : 0.0;
  };
  const double threshold = std::exp(-1.0);
  double previous = 1.0;
  for (int lag = 1; lag <= max_lag; ++lag) {
    const double c = correlation(lag);
    if (c < threshold) {
      return lag - 1 + (previous - threshold) / (previous - c);
    }
    previous = c;
  }
  return max_lag;
}

}  // namespace

std::optional<ViewTurn> MeasureViewTurn(const std::vector<BodyFrame>& a,
                                        const std::vector<BodyFrame>& b,
                                        const Eigen::Matrix3d& b_from_a_true,
                                        double max_gap_s) {
  std::vector<Eigen::Vector3d> pa, pb;
  ViewTurn out;
  const int64_t max_gap_ns = std::llround(max_gap_s * 1e9);
  for (const BodyFrame& fa : a) {
    if (fa.bodies.empty()) continue;
    // The frame of b nearest in time.
    const auto later = std::lower_bound(
        b.begin(), b.end(), fa.t_client_ns,
        [](const BodyFrame& f, int64_t t) { return f.t_client_ns < t; });
    const BodyFrame* nearest = nullptr;
    for (auto it : {later, later == b.begin() ? b.end() : std::prev(later)}) {
      if (it == b.end() || it->bodies.empty()) continue;
      if (!nearest || std::llabs(it->t_client_ns - fa.t_client_ns) <
                          std::llabs(nearest->t_client_ns - fa.t_client_ns))
        nearest = &*it;
    }
    if (!nearest ||
        std::llabs(nearest->t_client_ns - fa.t_client_ns) > max_gap_ns)
      continue;
    const Body& ba = fa.bodies.front();
    const Body& bb = nearest->bodies.front();
    int used = 0;
    for (int j = 0; j < kJointCount; ++j) {
      if (ClassOf(JointAt(j)) == JointClass::kExtremity) continue;
      if (ba.joints[j].state != TrackingState::kTracked ||
          bb.joints[j].state != TrackingState::kTracked)
        continue;
      pa.push_back(ba.joints[j].position_in_sensor);
      pb.push_back(bb.joints[j].position_in_sensor);
      ++used;
    }
    out.frames += used > 0 ? 1 : 0;
  }
  if (pa.size() < 3) return std::nullopt;
  const Rigid3 fit = FitRigid(pb, pa);
  const Eigen::Matrix3d r = fit.RotationMatrix();
  out.points = static_cast<int64_t>(pa.size());
  out.fitted_deg = Degrees(RotationAngle(r));
  out.true_deg = Degrees(RotationAngle(b_from_a_true));
  out.short_deg = out.true_deg - out.fitted_deg;
  out.error_deg = Degrees(RotationAngle(r * b_from_a_true.transpose()));
  return out;
}

double HorizontalLineAngle(const Eigen::Vector3d& left,
                           const Eigen::Vector3d& right) {
  const Eigen::Vector3d v = left - right;
  return std::atan2(v.x(), v.z());
}

std::optional<TurnGain> MeasureTurnGain(std::span<const double> tracker_rad,
                                        std::span<const double> reference_rad) {
  const size_t n = std::min(tracker_rad.size(), reference_rad.size());
  if (n < 3) return std::nullopt;
  const std::vector<double> y = Unwrapped(tracker_rad.first(n));
  const std::vector<double> x = Unwrapped(reference_rad.first(n));
  double mx = 0, my = 0;
  for (size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, syy = 0, sxy = 0;
  for (size_t k = 0; k < n; ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    syy += (y[k] - my) * (y[k] - my);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  if (sxx <= 0) return std::nullopt;
  TurnGain g;
  g.gain = sxy / sxx;
  g.correlation = syy > 0 ? sxy / std::sqrt(sxx * syy) : 0;
  g.tracker_range_deg = Degrees(Range(y));
  g.reference_range_deg = Degrees(Range(x));
  g.samples = static_cast<int64_t>(n);
  return g;
}

FitResidual MeasureFitResidual(const std::vector<OptionalJoints>& tracker,
                               const std::vector<JointPositions>& reference,
                               double rate_hz) {
  JointRotations identity;
  identity.fill(Eigen::Quaterniond::Identity());
  return MeasureFitResidual(
      tracker, reference,
      std::vector<JointRotations>(reference.size(), identity), rate_hz);
}

FitResidual MeasureFitResidual(
    const std::vector<OptionalJoints>& tracker,
    const std::vector<JointPositions>& reference,
    const std::vector<JointRotations>& reference_rotation, double rate_hz) {
  FitResidual out;
  const size_t frames =
      std::min({tracker.size(), reference.size(), reference_rotation.size()});
  out.frames = static_cast<int64_t>(frames);
  if (frames == 0) return out;
  // Alternate: the transform given the offsets, the offsets given the
  // transform, each over the samples the previous round left within 100 mm.
  Rigid3 tracker_from_ref;
  JointArray<Eigen::Vector3d> offset;
  offset.fill(Eigen::Vector3d::Zero());
  std::vector<JointArray<bool>> within(frames);
  for (size_t k = 0; k < frames; ++k) {
    for (int j = 0; j < kJointCount; ++j)
      within[k][j] = tracker[k][j].has_value();
  }
  auto point = [&](size_t k, int j) -> Eigen::Vector3d {
    return reference[k][j] + reference_rotation[k][j] * offset[j];
  };
  auto residual = [&](size_t k, int j) -> Eigen::Vector3d {
    return *tracker[k][j] - tracker_from_ref * point(k, j);
  };
  for (int round = 0; round < 20; ++round) {
    std::vector<Eigen::Vector3d> t_points, r_points;
    for (size_t k = 0; k < frames; ++k) {
      for (int j = 0; j < kJointCount; ++j) {
        if (!within[k][j]) continue;
        t_points.push_back(*tracker[k][j]);
        r_points.push_back(point(k, j));
      }
    }
    if (t_points.size() < 3) return out;
    tracker_from_ref = FitRigid(t_points, r_points);
    const Rigid3 ref_from_tracker = tracker_from_ref.Inverse();
    for (int j = 0; j < kJointCount; ++j) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (size_t k = 0; k < frames; ++k) {
        if (!within[k][j]) continue;
        sum += reference_rotation[k][j].conjugate() *
               (ref_from_tracker * *tracker[k][j] - reference[k][j]);
        ++n;
      }
      if (n > 0) offset[j] = sum / n;
    }
    for (size_t k = 0; k < frames; ++k) {
      for (int j = 0; j < kJointCount; ++j) {
        within[k][j] =
            tracker[k][j].has_value() && residual(k, j).norm() <= kFitOutlierM;
      }
    }
  }
  out.tracker_from_reference = tracker_from_ref;
  out.offsets = offset;
  const int window = 2 * static_cast<int>(std::ceil(rate_hz / 2 - 0.5)) + 1;
  const int half = window / 2;
  // Lags up to 5 s, or a third of a short record.
  const int max_lag =
      std::max(1, std::min(static_cast<int>(std::ceil(5 * rate_hz)),
                           static_cast<int>(frames / 3)));
  std::array<double, 3> sum_sq{}, fast_sq{};
  std::array<int64_t, 3> fast_n{}, over{}, all{}, in{};
  std::array<std::vector<double>, 3> lags;
  for (int j = 0; j < kJointCount; ++j) {
    const size_t c = static_cast<size_t>(ClassOf(JointAt(j)));
    std::vector<Eigen::Vector3d> e(frames, Eigen::Vector3d::Zero());
    for (size_t k = 0; k < frames; ++k) {
      if (!tracker[k][j]) continue;
      e[k] = residual(k, j);
      ++all[c];
      if (within[k][j]) {
        sum_sq[c] += e[k].squaredNorm();
        ++in[c];
      } else {
        ++over[c];
      }
    }
    for (size_t k = static_cast<size_t>(half);
         k + static_cast<size_t>(half) < frames; ++k) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      bool full = true;
      for (size_t m = k - static_cast<size_t>(half);
           m <= k + static_cast<size_t>(half) && full; ++m) {
        full = within[m][j];
        mean += e[m];
      }
      if (!full) continue;
      fast_sq[c] += (e[k] - mean / window).squaredNorm();
      ++fast_n[c];
    }
    std::vector<bool> present(frames);
    int64_t count = 0;
    for (size_t k = 0; k < frames; ++k) {
      present[k] = within[k][j];
      count += present[k] ? 1 : 0;
    }
    if (count >= 2 * static_cast<int64_t>(max_lag))
      lags[c].push_back(AutocorrelationLag(e, present, max_lag) / rate_hz);
  }
  for (size_t c = 0; c < 3; ++c) {
    ResidualClass& r = out.classes[c];
    r.samples = all[c];
    r.rms_m = in[c] ? std::sqrt(sum_sq[c] / static_cast<double>(in[c])) : 0;
    r.fast_rms_m =
        fast_n[c] ? std::sqrt(fast_sq[c] / static_cast<double>(fast_n[c])) : 0;
    r.over_100mm_share =
        all[c] ? static_cast<double>(over[c]) / static_cast<double>(all[c]) : 0;
    r.autocorrelation_s = Median(lags[c]);
  }
  return out;
}

}  // namespace trimo
