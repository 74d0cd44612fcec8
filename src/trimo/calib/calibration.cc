#include "trimo/calib/calibration.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "trimo/util/option_check.h"

namespace trimo {
namespace {

constexpr double kOutlierM = 0.05;

// One landmark at one grid time, as the sensors that saw it saw it.
struct Instance {
  int64_t k = 0;  // grid index
  int track = 0;
  std::vector<std::pair<uint32_t, Eigen::Vector3d>> views;  // sensor, point
  std::vector<double> weights;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // in the reference frame
};

struct Solution {
  uint32_t reference = 0;
  std::map<uint32_t, Rigid3> ref_from_sensor;
  std::vector<Instance> instances;
  double t0 = 0, step = 0;
  double duration_s = 0;
  std::map<uint32_t, int> observations;
  std::string solver_report;  // the last refinement's summary
};

// One sensor's wand samples (time-sorted) without brief wrong detections:
// a sample, or a run of them, that lies farther from the samples before
// and after it than the tip can move meanwhile, where those two agree with
// each other, within max_jump_window_s. Such a run is something else taken
// for the tip (a hand, a head) for a frame or a few; interpolated with the
// true tip it would break a floor mark's rest in two, and lift the
// instants between into the air.
std::vector<const PointSample*> WithoutBriefJumps(
    const std::vector<const PointSample*>& list, const CalibrationOptions& o) {
  constexpr double kSlackM = 0.05;  // detection error and a moving hand's
  auto reachable = [&](const PointSample& a, const PointSample& b) {
    return (b.in_sensor - a.in_sensor).norm() <=
           o.max_tip_speed_mps * std::abs(b.t_s - a.t_s) + kSlackM;
  };
  std::vector<const PointSample*> out;
  out.reserve(list.size());
  const size_t n = list.size();
  for (size_t i = 0; i < n; ++i) {
    const PointSample& p = *list[i];
    bool jump = false;
    for (size_t a = i; a-- > 0 && !jump;) {
      if (p.t_s - list[a]->t_s > o.max_jump_window_s) break;
      if (reachable(*list[a], p)) continue;
      for (size_t b = i + 1; b < n && !jump; ++b) {
        if (list[b]->t_s - p.t_s > o.max_jump_window_s) break;
        jump = !reachable(p, *list[b]) && reachable(*list[a], *list[b]);
      }
    }
    if (!jump) out.push_back(list[i]);
  }
  return out;
}

// Interpolates every sensor's samples of every track onto one time grid.
std::vector<Instance> MatchByTime(std::span<const PointSample> samples,
                                  const CalibrationOptions& o, double* t0_out,
                                  double* duration_out) {
  std::map<std::pair<uint32_t, int>, std::vector<const PointSample*>> tracks;
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const PointSample& s : samples) {
    if (!s.in_sensor.allFinite() || !std::isfinite(s.t_s)) continue;
    tracks[{s.sensor_id, s.track}].push_back(&s);
    t0 = std::min(t0, s.t_s);
    t1 = std::max(t1, s.t_s);
  }
  *t0_out = t0;
  *duration_out = t1 > t0 ? t1 - t0 : 0;
  const double step = 1.0 / o.grid_rate_hz;
  std::map<std::pair<int64_t, int>, Instance> by_key;
  for (auto& [key, list] : tracks) {
    std::sort(list.begin(), list.end(),
              [](const PointSample* a, const PointSample* b) {
                return a->t_s < b->t_s;
              });
    if (key.second == 0) list = WithoutBriefJumps(list, o);
    for (size_t i = 0; i + 1 < list.size(); ++i) {
      const PointSample& a = *list[i];
      const PointSample& b = *list[i + 1];
      const bool still = (b.in_sensor - a.in_sensor).norm() <= o.rest_radius_m;
      const auto sensor_gap = o.sensor_max_gap_s.find(key.first);
      const double moving_gap = sensor_gap != o.sensor_max_gap_s.end()
                                    ? sensor_gap->second
                                    : o.max_gap_s;
      const double gap_limit =
          still ? std::max(o.max_still_gap_s, moving_gap) : moving_gap;
      if (b.t_s - a.t_s > gap_limit || b.t_s <= a.t_s) continue;
      const auto k_begin = static_cast<int64_t>(std::ceil((a.t_s - t0) / step));
      for (int64_t k = k_begin; t0 + static_cast<double>(k) * step < b.t_s;
           ++k) {
        const double t = t0 + static_cast<double>(k) * step;
        const double f = (t - a.t_s) / (b.t_s - a.t_s);
        Instance& in = by_key[{k, key.second}];
        in.k = k;
        in.track = key.second;
        in.views.emplace_back(key.first,
                              (1 - f) * a.in_sensor + f * b.in_sensor);
        in.weights.push_back(std::min(a.weight, b.weight));
      }
    }
  }
  std::vector<Instance> out;
  out.reserve(by_key.size());
  for (auto& [key, in] : by_key) out.push_back(std::move(in));
  return out;
}

// The coordinate-wise median of points.
Eigen::Vector3d MedianPoint(std::span<const Eigen::Vector3d> points) {
  std::array<std::vector<double>, 3> c;
  for (const Eigen::Vector3d& p : points)
    for (int k = 0; k < 3; ++k) c[static_cast<size_t>(k)].push_back(p[k]);
  Eigen::Vector3d median;
  for (int k = 0; k < 3; ++k) {
    std::vector<double>& v = c[static_cast<size_t>(k)];
    std::sort(v.begin(), v.end());
    const size_t m = v.size();
    median[k] = m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
  }
  return median;
}

// Each instance's position in the reference frame: the weighted mean of
// the placed sensors' views, leaving out, where three or more views agree
// and one does not, the views farther than kOutlierM from their median (a
// wrong detection must not pull the point the others place).
void UpdateWorldPoints(Solution& s) {
  std::vector<Eigen::Vector3d> placed;
  std::vector<double> weights;
  for (Instance& in : s.instances) {
    placed.clear();
    weights.clear();
    for (size_t v = 0; v < in.views.size(); ++v) {
      auto it = s.ref_from_sensor.find(in.views[v].first);
      if (it == s.ref_from_sensor.end()) continue;
      placed.push_back(it->second * in.views[v].second);
      weights.push_back(in.weights[v]);
    }
    if (placed.empty()) continue;
    const Eigen::Vector3d median =
        placed.size() >= 3 ? MedianPoint(placed) : Eigen::Vector3d::Zero();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = 0;
    for (size_t v = 0; v < placed.size(); ++v) {
      if (placed.size() >= 3 && (placed[v] - median).norm() > kOutlierM)
        continue;
      sum += weights[v] * placed[v];
      wsum += weights[v];
    }
    if (wsum > 0) in.world = sum / wsum;
  }
}

// The pose that maps b onto a, robust to wrong pairs (a false detection,
// a person's hand taken for the wand): RANSAC over three pairs, the pose
// with most pairs within kOutlierM, refitted on those. Deterministic.
Rigid3 FitRigidRobust(std::span<const Eigen::Vector3d> a,
                      std::span<const Eigen::Vector3d> b, int* inliers_out) {
  const size_t n = a.size();
  std::vector<size_t> best;
  if (n >= 3) {
    std::mt19937_64 rng(12345);
    std::uniform_int_distribution<size_t> pick(0, n - 1);
    std::vector<size_t> in;
    for (int iteration = 0; iteration < 300; ++iteration) {
      const size_t i = pick(rng), j = pick(rng), k = pick(rng);
      if (i == j || j == k || i == k) continue;
      // Three nearly collinear points do not fix a rotation.
      const Eigen::Vector3d u = b[j] - b[i], w = b[k] - b[i];
      if (u.cross(w).norm() < 0.01) continue;
      const Eigen::Vector3d sa[] = {a[i], a[j], a[k]};
      const Eigen::Vector3d sb[] = {b[i], b[j], b[k]};
      const Rigid3 candidate = FitRigid(sa, sb);
      in.clear();
      for (size_t m = 0; m < n; ++m)
        if ((candidate * b[m] - a[m]).norm() <= kOutlierM) in.push_back(m);
      if (in.size() > best.size()) best = in;
    }
  }
  if (best.size() < 3) {
    // No three pairs agree on a pose: there is nothing to fit.
    if (inliers_out) *inliers_out = static_cast<int>(best.size());
    return n >= 3 ? FitRigid(a, b) : Rigid3();
  }
  // Refit on the consensus, then gather the pairs that fit the refit.
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Vector3d> ia, ib;
    for (size_t m : best) {
      ia.push_back(a[m]);
      ib.push_back(b[m]);
    }
    Rigid3 fit = FitRigid(ia, ib);
    std::vector<size_t> next;
    for (size_t m = 0; m < n; ++m)
      if ((fit * b[m] - a[m]).norm() <= kOutlierM) next.push_back(m);
    if (next.size() < 3 || round == 1) {
      if (inliers_out) *inliers_out = static_cast<int>(best.size());
      return fit;
    }
    best = next;
  }
  return FitRigid(a, b);  // not reached
}

struct SensorResidual {
  SensorResidual(const Eigen::Vector3d& p, double w)
      : p_(p), w_(std::sqrt(w)) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* x, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rot(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> trans(t);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> point(x);
    const Eigen::Matrix<T, 3, 1> e = rot * p_.cast<T>() + trans - point;
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * e[i];
    return true;
  }
  Eigen::Vector3d p_;
  double w_;
};

struct ReferenceResidual {
  ReferenceResidual(const Eigen::Vector3d& p, double w)
      : p_(p), w_(std::sqrt(w)) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * (T(p_[i]) - x[i]);
    return true;
  }
  Eigen::Vector3d p_;
  double w_;
};

// Bundle adjustment of the sensors' poses and the landmarks' positions
// (the reference sensor fixed), Huber-weighted. Then the views farther than
// kOutlierM from their landmark (wrong detections: Huber only limits their
// pull) are left out and it is solved once more, each view now also
// weighted by its precision when `precision_weights` (the wand's, by
// distance: CalibrationOptions::wand_sigma_at_1m_m). Not in the first
// solve: a wrong detection near a sensor would weigh most of all before it
// is found out. A solve Ceres reports unusable is an error.
Status Refine(Solution& s, const CalibrationOptions& o,
              bool precision_weights) {
  // Relative to a tip at 1.5 m (1 there), so that the Huber threshold keeps
  // its meaning in metres for the middle of the room.
  const auto sigma = [&](double z) {
    return o.wand_sigma_at_1m_m *
           std::pow(std::max(z, 0.3), o.wand_sigma_exponent);
  };
  // At most 10 times a mid-room view's weight (a tip 0.9 m away): nearer,
  // what limits a position is no longer the detector's noise.
  const auto weight = [&](const Instance& in, size_t v, int round) {
    if (!precision_weights || round == 0) return in.weights[v];
    const double r = sigma(1.5) / sigma(in.views[v].second.z());
    return in.weights[v] * std::min(r * r, 10.0);
  };
  // A view is an outlier beyond 5 cm, or, weighted by its precision,
  // beyond six of its sigmas but at least 1 cm: a wrong detection near a
  // sensor that happens to lie within 5 cm of the wand would otherwise
  // pull with the weight of a near view.
  const auto outlier_m = [&](const Instance& in, size_t v) {
    if (!precision_weights) return kOutlierM;
    return std::clamp(6 * sigma(in.views[v].second.z()), 0.01, kOutlierM);
  };
  std::vector<std::vector<bool>> keep(s.instances.size());
  for (size_t i = 0; i < s.instances.size(); ++i)
    keep[i].assign(s.instances[i].views.size(), true);
  for (int round = 0; round < 2; ++round) {
    if (round == 1) {
      int dropped = 0;
      for (size_t i = 0; i < s.instances.size(); ++i) {
        const Instance& in = s.instances[i];
        for (size_t v = 0; v < in.views.size(); ++v) {
          auto it = s.ref_from_sensor.find(in.views[v].first);
          if (it == s.ref_from_sensor.end()) continue;
          if ((it->second * in.views[v].second - in.world).norm() >
              outlier_m(in, v)) {
            keep[i][v] = false;
            ++dropped;
          }
        }
      }
      if (dropped == 0 && !precision_weights) break;
    }
    ceres::Problem problem;
    struct Params {
      std::array<double, 4> q;  // x, y, z, w (Eigen's storage order)
      std::array<double, 3> t;
    };
    std::map<uint32_t, Params> params;
    for (const auto& [id, pose] : s.ref_from_sensor) {
      if (id == s.reference) continue;
      Params& p = params[id];
      const Eigen::Quaterniond& q = pose.rotation;
      p.q = {q.x(), q.y(), q.z(), q.w()};
      p.t = {pose.translation.x(), pose.translation.y(), pose.translation.z()};
    }
    std::vector<std::array<double, 3>> points(s.instances.size());
    for (size_t i = 0; i < s.instances.size(); ++i) {
      Instance& in = s.instances[i];
      int kept = 0;
      for (size_t v = 0; v < in.views.size(); ++v)
        kept += keep[i][v] && s.ref_from_sensor.count(in.views[v].first);
      if (kept < 2) continue;
      points[i] = {in.world.x(), in.world.y(), in.world.z()};
      for (size_t v = 0; v < in.views.size(); ++v) {
        const uint32_t id = in.views[v].first;
        if (!keep[i][v] || !s.ref_from_sensor.count(id)) continue;
        auto* loss = new ceres::HuberLoss(o.huber_m);
        if (id == s.reference) {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<ReferenceResidual, 3, 3>(
                  new ReferenceResidual(in.views[v].second,
                                        weight(in, v, round))),
              loss, points[i].data());
        } else {
          Params& p = params.at(id);
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<SensorResidual, 3, 4, 3, 3>(
                  new SensorResidual(in.views[v].second, weight(in, v, round))),
              loss, p.q.data(), p.t.data(), points[i].data());
        }
      }
    }
    for (auto& [id, p] : params) {
      if (problem.HasParameterBlock(p.q.data()))
        problem.SetManifold(p.q.data(), new ceres::EigenQuaternionManifold());
    }
    if (problem.NumResidualBlocks() == 0) break;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = 50;
    so.num_threads = 2;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      return InternalError(fmt::format(
          "the calibration's refinement by Ceres failed: {}", summary.message));
    }
    s.solver_report = fmt::format(
        "Ceres: {} residuals, {} iterations, cost {:.4g} -> {:.4g}, {}",
        summary.num_residuals, summary.iterations.size(), summary.initial_cost,
        summary.final_cost,
        summary.termination_type == ceres::CONVERGENCE
            ? "converged"
            : "stopped before converging: " + summary.message);
    for (auto& [id, p] : params) {
      if (!problem.HasParameterBlock(p.q.data())) continue;
      s.ref_from_sensor[id] =
          Rigid3(Eigen::Quaterniond(p.q[3], p.q[0], p.q[1], p.q[2]),
                 Eigen::Vector3d(p.t[0], p.t[1], p.t[2]));
    }
    UpdateWorldPoints(s);
  }
  return Status::Ok();
}

// Places every sensor relative to the one with most shared samples.
StatusOr<Solution> SolvePoses(std::span<const PointSample> samples,
                              const std::map<uint32_t, PinholeCamera>& sensors,
                              const CalibrationOptions& o, const char* what,
                              bool precision_weights) {
  if (sensors.empty()) return InvalidArgumentError("no sensors to calibrate");
  TRIMO_RETURN_IF_ERROR(o.Check());
  Solution s;
  for (const PointSample& p : samples) ++s.observations[p.sensor_id];
  for (const auto& [id, cam] : sensors) {
    if (!s.observations.count(id)) {
      return FailedPreconditionError(fmt::format(
          "sensor {} never saw the {}: check that it is connected and that "
          "the {} passes through its view",
          id, what, what));
    }
  }
  s.step = 1.0 / o.grid_rate_hz;
  s.instances = MatchByTime(samples, o, &s.t0, &s.duration_s);
  // Shared counts per sensor pair.
  std::map<uint32_t, int> shared;
  for (const Instance& in : s.instances) {
    if (in.views.size() < 2) continue;
    for (const auto& [id, p] : in.views) ++shared[id];
  }
  if (sensors.size() == 1) {
    s.reference = sensors.begin()->first;
    s.ref_from_sensor[s.reference] = Rigid3();
    UpdateWorldPoints(s);
    return s;
  }
  uint32_t best = sensors.begin()->first;
  for (const auto& [id, cam] : sensors)
    if (shared[id] > shared[best]) best = id;
  s.reference = best;
  s.ref_from_sensor[best] = Rigid3();
  while (s.ref_from_sensor.size() < sensors.size()) {
    // The unplaced sensor sharing most samples with the placed ones.
    std::map<uint32_t, std::vector<size_t>> common;
    for (size_t i = 0; i < s.instances.size(); ++i) {
      const Instance& in = s.instances[i];
      bool placed_view = false;
      for (const auto& [id, p] : in.views)
        if (s.ref_from_sensor.count(id)) placed_view = true;
      if (!placed_view) continue;
      for (const auto& [id, p] : in.views)
        if (!s.ref_from_sensor.count(id) && sensors.count(id))
          common[id].push_back(i);
    }
    uint32_t next = 0;
    size_t most = 0;
    for (const auto& [id, cam] : sensors) {
      if (s.ref_from_sensor.count(id)) continue;
      if (common[id].size() >= most) {
        if (common[id].size() > most || next == 0) next = id;
        most = std::max(most, common[id].size());
      }
    }
    if (static_cast<int>(most) < o.min_samples) {
      return FailedPreconditionError(fmt::format(
          "sensor {} shares only {} {} positions with the sensors already "
          "placed (at least {} are needed; it gave {} samples): move the {} "
          "where it and another sensor both see it",
          next, most, what, o.min_samples, s.observations[next], what));
    }
    UpdateWorldPoints(s);
    std::vector<Eigen::Vector3d> a, b;
    for (size_t i : common[next]) {
      const Instance& in = s.instances[i];
      a.push_back(in.world);
      for (const auto& [id, p] : in.views)
        if (id == next) b.push_back(p);
    }
    // Degenerate motion: all points near one line.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : b) mean += p / static_cast<double>(b.size());
    Eigen::MatrixXd centred(3, static_cast<long>(b.size()));
    for (size_t i = 0; i < b.size(); ++i)
      centred.col(static_cast<long>(i)) = b[i] - mean;
    const Eigen::Vector3d sv =
        Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues() /
        std::sqrt(static_cast<double>(b.size()));
    if (sv[1] < 0.03) {
      return FailedPreconditionError(fmt::format(
          "the {} positions sensor {} shares with the others lie on a line "
          "(spread across it {:.1f} cm): move the {} in more than one "
          "direction",
          what, next, sv[1] * 100, what));
    }
    int inliers = 0;
    const Rigid3 fit = FitRigidRobust(a, b, &inliers);
    if (inliers < o.min_samples) {
      return FailedPreconditionError(fmt::format(
          "sensor {} shares {} {} positions with the sensors already placed, "
          "but only {} of them agree on one pose (at least {} are needed): "
          "keep other round things out of view while waving",
          next, most, what, inliers, o.min_samples));
    }
    // A wand's tip is found within millimetres: a sensor whose shared
    // positions mostly disagree with the pose the rest agree on has taken
    // something else for it (a swinging hand) most of the time, and that
    // pose may be the hand's coincidence with the tip. (A tracker's
    // landmarks disagree by centimetres from view to view: not for them.)
    if (precision_weights && 2 * static_cast<size_t>(inliers) < a.size()) {
      return FailedPreconditionError(fmt::format(
          "sensor {} shares {} {} positions with the sensors already placed, "
          "but only {} of them agree on one pose: it has taken something else "
          "for the {} (a hand, a round lamp) in most of its frames; keep "
          "other round things out of its view and wave where it sees the {}",
          next, a.size(), what, inliers, what, what));
    }
    s.ref_from_sensor[next] = fit;
  }
  if (o.refine) {
    UpdateWorldPoints(s);
    TRIMO_RETURN_IF_ERROR(Refine(s, o, precision_weights));
  }
  UpdateWorldPoints(s);
  return s;
}

Calibration MakeCalibration(const Solution& s, const Rigid3& world_from_ref,
                            const std::map<uint32_t, PinholeCamera>& sensors,
                            CalibrationMethod method, WorldFrame world_frame,
                            std::string world_frame_description) {
  Calibration c;
  c.method = method;
  c.world_frame = world_frame;
  c.world_frame_description = std::move(world_frame_description);
  c.solver_report =
      s.solver_report.empty() ? "closed form, not refined" : s.solver_report;
  c.created_unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  c.duration_s = s.duration_s;
  double all_sq = 0;
  int all_n = 0;
  for (const auto& [id, cam] : sensors) {
    SensorCalibration sc;
    sc.sensor_id = id;
    sc.intrinsics = cam;
    sc.world_from_sensor = world_from_ref * s.ref_from_sensor.at(id);
    auto obs = s.observations.find(id);
    sc.observations = obs == s.observations.end() ? 0 : obs->second;
    double sq = 0;
    int inliers = 0;
    for (const Instance& in : s.instances) {
      if (in.views.size() < 2) continue;
      for (const auto& [vid, p] : in.views) {
        if (vid != id) continue;
        ++sc.matched;
        const double e2 =
            (s.ref_from_sensor.at(id) * p - in.world).squaredNorm();
        // Gross errors (a wrong detection) are counted, not averaged in.
        if (e2 > kOutlierM * kOutlierM) {
          ++sc.outliers;
          continue;
        }
        sq += e2;
        ++inliers;
      }
    }
    sc.residual_rms_m = inliers ? std::sqrt(sq / inliers) : 0;
    all_sq += sq;
    all_n += inliers;
    c.sensors.push_back(sc);
  }
  c.residual_rms_m = all_n ? std::sqrt(all_sq / all_n) : 0;
  return c;
}

// The landmark's path in the reference frame: per grid time the mean of
// the sensors' views that agree with their coordinate-wise median (within
// 5 cm), so one sensor's wrong detection does not move a still period; a
// time whose views all disagree is left out.
std::vector<std::pair<double, Eigen::Vector3d>> Trajectory(const Solution& s,
                                                           int track) {
  std::vector<std::pair<double, Eigen::Vector3d>> out;
  std::vector<double> c;
  std::vector<Eigen::Vector3d> views;
  for (const Instance& in : s.instances) {
    if (in.track != track) continue;
    views.clear();
    for (const auto& [id, p] : in.views) {
      auto it = s.ref_from_sensor.find(id);
      if (it != s.ref_from_sensor.end()) views.push_back(it->second * p);
    }
    if (views.empty()) continue;
    Eigen::Vector3d median;
    for (int k = 0; k < 3; ++k) {
      c.clear();
      for (const auto& v : views) c.push_back(v[k]);
      std::sort(c.begin(), c.end());
      const size_t m = c.size();
      median[k] = m % 2 ? c[m / 2] : 0.5 * (c[m / 2 - 1] + c[m / 2]);
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int agree = 0;
    for (const auto& v : views) {
      if ((v - median).norm() > kOutlierM) continue;
      sum += v;
      ++agree;
    }
    if (agree == 0 || (views.size() >= 2 && agree < 2)) continue;
    out.emplace_back(s.t0 + static_cast<double>(in.k) * s.step, sum / agree);
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace

void AppendSkeletonLandmarks(uint32_t sensor_id, double t_s, const Body& body,
                             std::vector<PointSample>* out) {
  auto tracked = [&](JointType j) {
    return body.joints[j].state == TrackingState::kTracked;
  };
  auto at = [&](JointType j) { return body.joints[j].position_in_sensor; };
  for (JointType j :
       {JointType::kSpineBase, JointType::kSpineMid, JointType::kNeck,
        JointType::kHead, JointType::kSpineShoulder}) {
    if (tracked(j))
      out->push_back({sensor_id, t_s, static_cast<int>(j), at(j), 1});
  }
  for (JointType left :
       {JointType::kShoulderLeft, JointType::kElbowLeft, JointType::kHipLeft,
        JointType::kKneeLeft, JointType::kAnkleLeft, JointType::kFootLeft}) {
    const JointType right = MirrorJoint(left);
    if (!tracked(left) || !tracked(right)) continue;
    out->push_back({sensor_id, t_s, 100 + static_cast<int>(left),
                    0.5 * (at(left) + at(right)), 1});
  }
}

double ViewCoverage(const PinholeCamera& camera,
                    std::span<const Eigen::Vector3d> tips) {
  constexpr int kParts = 3;
  bool seen[kParts][kParts][kParts] = {};
  int cells = 0;
  for (const Eigen::Vector3d& p : tips) {
    const auto px = camera.Project(p);
    if (!px || !camera.InImage(*px) || p.z() < 0.5) continue;
    const int u =
        std::min(kParts - 1, static_cast<int>(kParts * px->x() / camera.width));
    const int v = std::min(kParts - 1,
                           static_cast<int>(kParts * px->y() / camera.height));
    const int z = p.z() < 1.5 ? 0 : (p.z() < 2.5 ? 1 : 2);
    if (!seen[u][v][z]) {
      seen[u][v][z] = true;
      ++cells;
    }
  }
  return static_cast<double>(cells) / (kParts * kParts * kParts);
}

namespace {

constexpr std::pair<CalibrationMethod, std::string_view> kMethodNames[] = {
    {CalibrationMethod::kWand, "wand"},
    {CalibrationMethod::kTwoPosition, "two-position"},
    {CalibrationMethod::kSkeleton, "skeleton"},
};
constexpr std::pair<WorldFrame, std::string_view> kWorldFrameNames[] = {
    {WorldFrame::kFloorMarks, "floor-marks"},
    {WorldFrame::kStillPositions, "still-positions"},
    {WorldFrame::kPerson, "person"},
    {WorldFrame::kFloorPlane, "floor-plane"},
    {WorldFrame::kReferenceSensor, "reference-sensor"},
};

template <typename Enum, size_t N>
std::string_view NameIn(const std::pair<Enum, std::string_view> (&names)[N],
                        Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "?";
}

template <typename Enum, size_t N>
std::optional<Enum> NamedIn(const std::pair<Enum, std::string_view> (&names)[N],
                            std::string_view name) {
  for (const auto& [v, n] : names)
    if (n == name) return v;
  return std::nullopt;
}

}  // namespace

std::string_view CalibrationMethodName(CalibrationMethod method) {
  return NameIn(kMethodNames, method);
}
std::optional<CalibrationMethod> CalibrationMethodNamed(std::string_view name) {
  return NamedIn(kMethodNames, name);
}
std::string_view WorldFrameName(WorldFrame frame) {
  return NameIn(kWorldFrameNames, frame);
}
std::optional<WorldFrame> WorldFrameNamed(std::string_view name) {
  return NamedIn(kWorldFrameNames, name);
}

Status CalibrationOptions::Check() const {
  TRIMO_RETURN_IF_ERROR(CheckOptions({
      {"grid_rate_hz", grid_rate_hz, {0, 1000, true, false}},
      {"max_gap_s", max_gap_s, {0, 10, true, false}},
      {"max_still_gap_s", max_still_gap_s, {0, 10, true, false}},
      {"max_tip_speed_mps", max_tip_speed_mps, OptionRange::Positive()},
      {"max_jump_window_s", max_jump_window_s, OptionRange::NotNegative()},
      {"min_samples", static_cast<double>(min_samples),
       OptionRange::AtLeast(3)},
      {"huber_m", huber_m, OptionRange::Positive()},
      {"tip_radius_m", tip_radius_m, OptionRange::Positive()},
      {"rest_min_s", rest_min_s, OptionRange::Positive()},
      {"rest_radius_m", rest_radius_m, OptionRange::Positive()},
      {"wand_sigma_at_1m_m", wand_sigma_at_1m_m, OptionRange::Positive()},
      {"wand_sigma_exponent", wand_sigma_exponent, OptionRange::Within(0, 10)},
      {"min_walk_spread_m", min_walk_spread_m, OptionRange::NotNegative()},
  }));
  if (!first_mark_in_world.allFinite())
    return InvalidArgumentError("option first_mark_in_world is not finite");
  for (const auto& [sensor, gap] : sensor_max_gap_s)
    TRIMO_RETURN_IF_ERROR(
        CheckOption(fmt::format("sensor_max_gap_s of sensor {}", sensor), gap,
                    {0, 10, true, false}));
  return Status::Ok();
}

const SensorCalibration* Calibration::Find(uint32_t sensor_id) const {
  for (const SensorCalibration& s : sensors)
    if (s.sensor_id == sensor_id) return &s;
  return nullptr;
}

std::vector<Rest> FindRests(
    std::span<const std::pair<double, Eigen::Vector3d>> trajectory,
    double min_s, double radius_m) {
  // A rest: points near their running mean, the segment ending once no
  // point has come near it for 1 s. Stray points in between (wrong
  // detections while a person hides the wand from most sensors) do not
  // end it, as long as at least half the segment's points are near.
  constexpr double kGapS = 1.0;
  std::vector<Rest> rests;
  size_t i = 0;
  while (i < trajectory.size()) {
    Eigen::Vector3d sum = trajectory[i].second;
    size_t count = 1, last = i, j = i + 1;
    for (; j < trajectory.size(); ++j) {
      if (trajectory[j].first - trajectory[last].first > kGapS) break;
      const Eigen::Vector3d mean = sum / static_cast<double>(count);
      if ((trajectory[j].second - mean).norm() > radius_m) continue;
      sum += trajectory[j].second;
      ++count;
      last = j;
    }
    const double span = trajectory[last].first - trajectory[i].first;
    const size_t in_span = last - i + 1;
    if (span >= min_s && 2 * count >= in_span) {
      rests.push_back({sum / static_cast<double>(count), trajectory[i].first,
                       trajectory[last].first});
      i = last + 1;
    } else {
      ++i;
    }
  }
  return rests;
}

StatusOr<Rigid3> WorldFromFloorMarks(const Eigen::Vector3d& origin_mark,
                                     const Eigen::Vector3d& x_mark,
                                     const Eigen::Vector3d& z_mark,
                                     double tip_radius_m) {
  const Eigen::Vector3d dx = x_mark - origin_mark;
  const Eigen::Vector3d dz = z_mark - origin_mark;
  const Eigen::Vector3d n = dz.cross(dx);
  if (dx.norm() < 0.2 || dz.norm() < 0.2 ||
      n.norm() < 0.2 * dx.norm() * dz.norm()) {
    return FailedPreconditionError(
        "the floor marks are too close together or in a line: set the tip on "
        "the floor at the origin, then about 1 m along +x, then 1 m along +z");
  }
  const Eigen::Vector3d up = n.normalized();
  const Eigen::Vector3d x = (dx - dx.dot(up) * up).normalized();
  const Eigen::Vector3d z = x.cross(up);
  Eigen::Matrix3d ref_from_world;
  ref_from_world.col(0) = x;
  ref_from_world.col(1) = up;
  ref_from_world.col(2) = z;
  const Eigen::Vector3d origin = origin_mark - tip_radius_m * up;
  return Rigid3(ref_from_world, origin).Inverse();
}

std::optional<FloorMarks> FindFloorMarks(
    std::span<const Rest> rests,
    std::span<const std::pair<double, Eigen::Vector3d>> trajectory,
    double tip_radius_m) {
  // The wand may also rest where it is no mark (held still before or
  // between them): the marks are the first three rests, in time order,
  // that lie in a plane the waving stays above, the second and third
  // roughly at right angles from the first (the convention says 1 m along
  // +x, then along +z; 30 degrees either way is allowed).
  const size_t n = rests.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      for (size_t k = j + 1; k < n; ++k) {
        const Eigen::Vector3d& o = rests[i].position;
        const Eigen::Vector3d dx = rests[j].position - o;
        const Eigen::Vector3d dz = rests[k].position - o;
        if (std::abs(dx.normalized().dot(dz.normalized())) > 0.5) continue;
        auto w = WorldFromFloorMarks(o, rests[j].position, rests[k].position,
                                     tip_radius_m);
        if (!w.ok()) continue;
        size_t below = 0;
        for (const auto& [t, p] : trajectory)
          below += (*w * p).y() < -0.05 ? 1 : 0;
        if (10 * below > trajectory.size()) continue;
        return FloorMarks{*w, i, j, k};
      }
    }
  }
  return std::nullopt;
}

StatusOr<Calibration> CalibrateWithWand(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options) {
  TRIMO_ASSIGN_OR_RETURN(Solution s,
                         SolvePoses(samples, sensors, options, "wand",
                                    /*precision_weights=*/true));
  const auto path = Trajectory(s, 0);
  const std::vector<Rest> rests =
      FindRests(path, options.rest_min_s, options.rest_radius_m);
  Rigid3 world_from_ref;
  WorldFrame kind = WorldFrame::kReferenceSensor;
  std::string frame = fmt::format(
      "sensor {}'s camera space (no floor marks found: set the wand tip on "
      "the floor at the origin, on +x, then on +z before waving it)",
      s.reference);
  if (auto marks = FindFloorMarks(rests, path, options.tip_radius_m)) {
    world_from_ref = marks->world_from_ref;
    kind = WorldFrame::kFloorMarks;
    frame = fmt::format(
        "floor marks at {:.1f} s, {:.1f} s and {:.1f} s: origin, +x, +z",
        rests[marks->origin].start_s, rests[marks->x].start_s,
        rests[marks->z].start_s);
  } else if (!rests.empty()) {
    frame += fmt::format(
        "; {} still periods found, no three of them floor marks", rests.size());
  }
  return MakeCalibration(s, world_from_ref, sensors, CalibrationMethod::kWand,
                         kind, frame);
}

StatusOr<WandPath> FusedWandPath(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options) {
  CalibrationOptions closed_form = options;
  closed_form.refine = false;
  TRIMO_ASSIGN_OR_RETURN(Solution s,
                         SolvePoses(samples, sensors, closed_form, "wand",
                                    /*precision_weights=*/true));
  return WandPath{s.reference, Trajectory(s, 0)};
}

Status CheckFloorMarks(std::span<const PointSample> samples,
                       const std::map<uint32_t, PinholeCamera>& sensors,
                       const CalibrationOptions& options) {
  TRIMO_ASSIGN_OR_RETURN(const WandPath wand,
                         FusedWandPath(samples, sensors, options));
  const auto& path = wand.points;
  const std::vector<Rest> rests =
      FindRests(path, options.rest_min_s, options.rest_radius_m);
  if (FindFloorMarks(rests, path, options.tip_radius_m)) return Status::Ok();
  constexpr std::string_view kWhatToDo =
      "hold the wand's tip still on the floor at the origin, then 1 m along "
      "+x, then 1 m along +z, 2 s on each";
  // Fewer than three: the user is taken to have set them in the order
  // asked, so the ones found are the first and the rest are named.
  if (rests.size() == 1) {
    return NotFoundError(
        "the floor marks are not found yet (1 of the 3 still periods, the "
        "origin if it came first): hold the wand's tip still on the floor "
        "on the +x mark (1 m along +x from the origin) for 2 s, then on the "
        "+z mark (1 m along +z)");
  }
  if (rests.size() == 2) {
    return NotFoundError(
        "the floor marks are not found yet (2 of the 3 still periods, the "
        "origin and +x if they came in that order): hold the wand's tip "
        "still on the floor on the +z mark (1 m along +z from the origin) "
        "for 2 s");
  }
  if (rests.empty()) {
    return NotFoundError(fmt::format(
        "the floor marks are not found yet (none of the 3 still periods): "
        "{}",
        kWhatToDo));
  }
  return NotFoundError(fmt::format(
      "the floor marks are not found yet ({} still periods, no three of them "
      "on the floor about 1 m apart at right angles): {}",
      rests.size(), kWhatToDo));
}

Status LevelWithPeople(std::span<const PointSample> landmarks,
                       Calibration* calibration) {
  // An upright person's spine is at most this far from vertical in a
  // sensor's view (a bend, a lean, a tracker's wobble): a body lying or
  // bending further says nothing of up.
  constexpr double kUprightCos = 0.9;  // about 25 degrees
  constexpr size_t kMinUpright = 30;   // a second of one sensor's frames
  // Every landmark in the calibration's world, by sensor and instant.
  struct Instant {
    std::optional<Eigen::Vector3d> shoulders, ankles, pelvis, feet;
  };
  std::map<std::pair<uint32_t, double>, Instant> instants;
  for (const PointSample& p : landmarks) {
    const SensorCalibration* s = calibration->Find(p.sensor_id);
    if (s == nullptr || !p.in_sensor.allFinite()) continue;
    Instant& in = instants[{p.sensor_id, p.t_s}];
    const Eigen::Vector3d world = s->world_from_sensor * p.in_sensor;
    if (p.track == kSkeletonTrackSpineShoulder) in.shoulders = world;
    if (p.track == kSkeletonTrackMidAnkles) in.ankles = world;
    if (p.track == kSkeletonTrackSpineBase) in.pelvis = world;
    if (p.track == kSkeletonTrackMidFeet) in.feet = world;
  }
  // Up from every sensor's own sense of the person's spine: first as the
  // plain mean, then again from the spines within 25 degrees of it.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& [key, in] : instants)
    if (in.shoulders && in.ankles)
      up += (*in.shoulders - *in.ankles).normalized();
  if (up.norm() == 0) {
    return FailedPreconditionError(
        "no sensor saw a person's spine and ankles while the wand was waved: "
        "nothing to level the world by");
  }
  up.normalize();
  Eigen::Vector3d upright = Eigen::Vector3d::Zero();
  size_t upright_n = 0;
  for (const auto& [key, in] : instants) {
    if (!in.shoulders || !in.ankles) continue;
    const Eigen::Vector3d d = (*in.shoulders - *in.ankles).normalized();
    if (d.dot(up) < kUprightCos) continue;
    upright += d;
    ++upright_n;
  }
  if (upright_n < kMinUpright) {
    return FailedPreconditionError(fmt::format(
        "the sensors saw a person upright in {} frames while the wand was "
        "waved (at least {} are needed to level the world by)",
        upright_n, kMinUpright));
  }
  up = upright.normalized();
  std::vector<double> feet;
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  size_t pelvis_n = 0;
  for (const auto& [key, in] : instants) {
    if (in.feet) feet.push_back(in.feet->dot(up));
    if (in.pelvis) {
      pelvis += *in.pelvis;
      ++pelvis_n;
    }
  }
  if (feet.empty() || pelvis_n == 0) {
    return FailedPreconditionError(
        "no sensor saw a person's feet and pelvis while the wand was waved: "
        "nothing to find the floor by");
  }
  // The 5th percentile: a foot on the floor, not one that glitched below.
  const size_t low = feet.size() / 20;
  std::nth_element(feet.begin(), feet.begin() + static_cast<long>(low),
                   feet.end());
  const double floor = feet[low];
  pelvis /= static_cast<double>(pelvis_n);
  const Eigen::Vector3d origin = pelvis - (pelvis.dot(up) - floor) * up;
  TRIMO_RETURN_IF_ERROR(RebaseWorld(up, origin, calibration));
  calibration->world_frame = WorldFrame::kPerson;
  calibration->world_frame_description = fmt::format(
      "from the people in view (no floor marks found): up along their spines "
      "in {} frames, floor at their feet, origin under their mean pelvis, +z "
      "along sensor {}'s view; set the wand tip on the floor at the origin, "
      "+x and +z for a frame of your own",
      upright_n, calibration->sensors.front().sensor_id);
  return Status::Ok();
}

Status RebaseWorld(const Eigen::Vector3d& up_in, const Eigen::Vector3d& origin,
                   Calibration* calibration) {
  if (calibration->sensors.empty())
    return FailedPreconditionError("the calibration places no sensor");
  const Eigen::Vector3d up = up_in.normalized();
  const SensorCalibration& reference = calibration->sensors.front();
  Eigen::Vector3d z =
      reference.world_from_sensor.rotation * Eigen::Vector3d::UnitZ();
  z -= z.dot(up) * up;
  if (z.norm() < 0.1) {
    return FailedPreconditionError(fmt::format(
        "sensor {} looks straight up or down: no level direction to take +z "
        "from",
        reference.sensor_id));
  }
  z.normalize();
  Eigen::Matrix3d old_from_new;
  old_from_new.col(0) = up.cross(z);
  old_from_new.col(1) = up;
  old_from_new.col(2) = z;
  const Rigid3 new_from_old = Rigid3(old_from_new, origin).Inverse();
  for (SensorCalibration& s : calibration->sensors)
    s.world_from_sensor = new_from_old * s.world_from_sensor;
  return Status::Ok();
}

Status RequireFloorMarks(const Calibration& c) {
  if (c.world_frame == WorldFrame::kFloorMarks) return Status::Ok();
  return FailedPreconditionError(fmt::format(
      "the floor marks were not found, and --require-floor-marks refuses "
      "any other world frame (this one: {}): set the wand's tip on the "
      "floor at the origin, then 1 m along +x, then 1 m along +z, still for "
      "2 s on each, and calibrate again",
      c.world_frame_description));
}

Status CheckWandPlacement(std::span<const PointSample> samples,
                          const std::map<uint32_t, PinholeCamera>& sensors,
                          const CalibrationOptions& options) {
  CalibrationOptions closed_form = options;
  closed_form.refine = false;
  return SolvePoses(samples, sensors, closed_form, "wand",
                    /*precision_weights=*/true)
      .status();
}

StatusOr<Calibration> CalibrateTwoPosition(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options) {
  if (sensors.empty()) return InvalidArgumentError("no sensors to calibrate");
  TRIMO_RETURN_IF_ERROR(options.Check());
  Solution s;
  s.step = 1.0 / options.grid_rate_hz;
  s.instances = MatchByTime(samples, options, &s.t0, &s.duration_s);
  for (const PointSample& p : samples) ++s.observations[p.sensor_id];
  // The two still positions, from each sensor's own samples.
  std::optional<std::pair<double, double>> first_marks;
  for (const auto& [id, cam] : sensors) {
    std::vector<std::pair<double, Eigen::Vector3d>> path;
    for (const PointSample& p : samples)
      if (p.sensor_id == id && p.track == 0)
        path.emplace_back(p.t_s, p.in_sensor);
    std::sort(path.begin(), path.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::vector<Rest> rests =
        FindRests(path, options.rest_min_s, options.rest_radius_m);
    if (rests.size() < 2) {
      return FailedPreconditionError(fmt::format(
          "sensor {} saw the wand held still at {} place(s); the two-position "
          "method needs two, seen by every sensor",
          id, rests.size()));
    }
    // Every sensor must see the same two marks: the first sensor's first
    // two, matched by time.
    if (!first_marks)
      first_marks = {0.5 * (rests[0].start_s + rests[0].end_s),
                     0.5 * (rests[1].start_s + rests[1].end_s)};
    auto overlapping = [&](double t) -> const Rest* {
      for (const Rest& r : rests)
        if (r.start_s <= t && r.end_s >= t) return &r;
      return nullptr;
    };
    const Rest* a = overlapping(first_marks->first);
    const Rest* b = overlapping(first_marks->second);
    if (!a || !b || a == b) {
      return FailedPreconditionError(fmt::format(
          "sensor {} did not see the wand held still at both places (at "
          "{:.1f} s and {:.1f} s) where the others did",
          id, first_marks->first, first_marks->second));
    }
    const Eigen::Vector3d d = b->position - a->position;
    const double horizontal = std::hypot(d.x(), d.z());
    if (horizontal < 0.2) {
      return FailedPreconditionError(
          fmt::format("sensor {} sees the two positions only {:.0f} cm apart",
                      id, horizontal * 100));
    }
    // Eq. 3.9; its sign from the displacement's other component.
    double theta = std::acos(std::clamp(d.x() / horizontal, -1.0, 1.0));
    if (d.z() < 0) theta = -theta;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
    // The first position at the origin mark (its tip above the floor).
    s.ref_from_sensor[id] =
        Rigid3(r, options.first_mark_in_world - r * a->position);
  }
  s.reference = sensors.begin()->first;
  UpdateWorldPoints(s);
  return MakeCalibration(
      s, Rigid3(), sensors, CalibrationMethod::kTwoPosition,
      WorldFrame::kStillPositions,
      "the first two still wand positions: origin, then +x; every sensor "
      "assumed upright");
}

namespace {

// The jackknife over five blocks of time: each block left out in turn,
// the poses solved again from the rest and expressed relative to the
// same reference sensor; sigma^2 = (n - 1) / n * sum of the squared
// moves from their mean. A solve that fails without its block leaves the
// uncertainty unknown.
void AddJackknifeUncertainty(std::span<const PointSample> samples,
                             const std::map<uint32_t, PinholeCamera>& sensors,
                             const CalibrationOptions& options,
                             const Solution& full, Calibration* c) {
  constexpr int kBlocks = 5;
  if (samples.empty() || sensors.size() < 2) return;
  double t0 = samples.front().t_s, t1 = t0;
  for (const PointSample& p : samples) {
    t0 = std::min(t0, p.t_s);
    t1 = std::max(t1, p.t_s);
  }
  const double block = (t1 - t0) / kBlocks;
  if (block <= 0) return;
  // Per sensor and block: the pose relative to the reference, as a move
  // from the full solution's (translation, rotation vector).
  std::map<uint32_t, std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>>
      moves;
  std::vector<PointSample> kept;
  for (int b = 0; b < kBlocks; ++b) {
    kept.clear();
    for (const PointSample& p : samples) {
      const int in =
          std::min(kBlocks - 1, static_cast<int>((p.t_s - t0) / block));
      if (in != b) kept.push_back(p);
    }
    auto part = SolvePoses(kept, sensors, options, "person's landmarks",
                           /*precision_weights=*/false);
    if (!part.ok() || !part->ref_from_sensor.count(full.reference)) return;
    const Rigid3 ref_from_part =
        part->ref_from_sensor.at(full.reference).Inverse();
    for (const auto& [id, pose] : full.ref_from_sensor) {
      const Rigid3 again = ref_from_part * part->ref_from_sensor.at(id);
      const Eigen::AngleAxisd turn(
          (again.rotation * pose.rotation.inverse()).normalized());
      moves[id].emplace_back(again.translation - pose.translation,
                             turn.angle() * turn.axis());
    }
  }
  for (SensorCalibration& sc : c->sensors) {
    const auto& m = moves[sc.sensor_id];
    if (m.size() != kBlocks) continue;
    Eigen::Vector3d mean_t = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean_r = Eigen::Vector3d::Zero();
    for (const auto& [t, r] : m) {
      mean_t += t / kBlocks;
      mean_r += r / kBlocks;
    }
    double sq_t = 0, sq_r = 0;
    for (const auto& [t, r] : m) {
      sq_t += (t - mean_t).squaredNorm();
      sq_r += (r - mean_r).squaredNorm();
    }
    const double scale = (kBlocks - 1.0) / kBlocks;
    sc.position_uncertainty_m = std::sqrt(scale * sq_t);
    sc.rotation_uncertainty_deg = std::sqrt(scale * sq_r) * 180 / M_PI;
  }
}

// How far the person walked, as the sensor with most pelvis samples saw
// it: the RMS spread of the pelvis about its mean along the longest axis
// across the sensor's up (the mean of mid-ankles to spine-at-shoulders).
struct Walk {
  uint32_t sensor_id = 0;
  double spread_m = 0;
};
Walk WalkSpread(std::span<const PointSample> samples) {
  std::map<uint32_t, std::vector<Eigen::Vector3d>> pelvis;
  std::map<uint32_t, std::map<double, Eigen::Vector3d>> shoulders, ankles;
  for (const PointSample& p : samples) {
    if (p.track == kSkeletonTrackSpineBase)
      pelvis[p.sensor_id].push_back(p.in_sensor);
    if (p.track == kSkeletonTrackSpineShoulder)
      shoulders[p.sensor_id][p.t_s] = p.in_sensor;
    if (p.track == kSkeletonTrackMidAnkles)
      ankles[p.sensor_id][p.t_s] = p.in_sensor;
  }
  Walk out;
  size_t most = 0;
  for (const auto& [id, points] : pelvis) {
    if (points.size() > most) {
      most = points.size();
      out.sensor_id = id;
    }
  }
  if (most < 2) return out;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& [t, p] : shoulders[out.sensor_id]) {
    auto a = ankles[out.sensor_id].find(t);
    if (a != ankles[out.sensor_id].end()) up += (p - a->second).normalized();
  }
  // Without the ankles: the camera's up, which a sensor that looks across
  // the room is close to.
  up = up.norm() > 0 ? Eigen::Vector3d(up.normalized())
                     : Eigen::Vector3d::UnitY();
  const std::vector<Eigen::Vector3d>& points = pelvis[out.sensor_id];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p / static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    Eigen::Vector3d d = p - mean;
    d -= d.dot(up) * up;
    scatter += d * d.transpose() / static_cast<double>(points.size());
  }
  out.spread_m = std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter)
                        .eigenvalues()
                        .maxCoeff()));
  return out;
}

}  // namespace

StatusOr<Calibration> CalibrateFromSkeletons(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  if (sensors.size() >= 2) {
    const Walk walk = WalkSpread(samples);
    if (walk.spread_m < options.min_walk_spread_m) {
      return FailedPreconditionError(fmt::format(
          "the person did not walk: their pelvis spread {:.2f} m across the "
          "floor as sensor {} saw it (at least {:.2f} m is needed; standing "
          "or turning in place leaves each sensor's turn about the person "
          "free): ask them to walk around the whole capture area, a circle "
          "of 2 m or more, for at least 20 s",
          walk.spread_m, walk.sensor_id, options.min_walk_spread_m));
    }
  }
  TRIMO_ASSIGN_OR_RETURN(
      Solution s, SolvePoses(samples, sensors, options, "person's landmarks",
                             /*precision_weights=*/false));
  // Up: from the mid-ankles to the spine at the shoulders.
  std::map<int64_t, Eigen::Vector3d> shoulders, ankles, pelvis, feet;
  for (const Instance& in : s.instances) {
    if (in.track == kSkeletonTrackSpineShoulder) shoulders[in.k] = in.world;
    if (in.track == kSkeletonTrackMidAnkles) ankles[in.k] = in.world;
    if (in.track == kSkeletonTrackSpineBase) pelvis[in.k] = in.world;
    if (in.track == kSkeletonTrackMidFeet) feet[in.k] = in.world;
  }
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& [k, p] : shoulders) {
    auto a = ankles.find(k);
    if (a != ankles.end()) up += (p - a->second).normalized();
  }
  Rigid3 world_from_ref;
  WorldFrame kind = WorldFrame::kReferenceSensor;
  std::string frame = fmt::format("sensor {}'s camera space", s.reference);
  if (up.norm() > 0 && !pelvis.empty() && !feet.empty()) {
    kind = WorldFrame::kPerson;
    up.normalize();
    double floor = std::numeric_limits<double>::infinity();
    for (const auto& [k, p] : feet) floor = std::min(floor, p.dot(up));
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& [k, p] : pelvis)
      centre += p / static_cast<double>(pelvis.size());
    const Eigen::Vector3d origin = centre - (centre.dot(up) - floor) * up;
    Eigen::Vector3d z = Eigen::Vector3d::UnitZ();  // the reference's view
    z = (z - z.dot(up) * up).normalized();
    Eigen::Matrix3d ref_from_world;
    ref_from_world.col(0) = up.cross(z);
    ref_from_world.col(1) = up;
    ref_from_world.col(2) = z;
    world_from_ref = Rigid3(ref_from_world, origin).Inverse();
    frame = fmt::format(
        "from the person: up along the spine, floor at the lowest foot, origin "
        "under the mean pelvis, +z along sensor {}'s view",
        s.reference);
  }
  Calibration c = MakeCalibration(s, world_from_ref, sensors,
                                  CalibrationMethod::kSkeleton, kind, frame);
  AddJackknifeUncertainty(samples, sensors, options, s, &c);
  return c;
}

}  // namespace trimo
