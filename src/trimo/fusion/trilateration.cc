#include "trimo/fusion/trilateration.h"

#include <Eigen/Dense>
#include <cmath>

#include "trimo/util/option_check.h"

namespace trimo {

Status NlsOptions::Check() const {
  return CheckOptions({
      {"c_threshold", c_threshold, OptionRange::Positive()},
      {"max_iterations", static_cast<double>(max_iterations),
       OptionRange::Within(1, 10000)},
  });
}

namespace {

// Rows of eq. 3.14 for i = 1..n-1 against sensor 0, into fixed storage.
int Linearize(std::span<const Eigen::Vector3d> s, std::span<const double> r,
              Eigen::Matrix<double, kMaxViews, 3>* a,
              Eigen::Matrix<double, kMaxViews, 1>* b) {
  const int n = static_cast<int>(
      std::min<size_t>(std::min(s.size(), r.size()), kMaxViews));
  for (int i = 1; i < n; ++i) {
    a->row(i - 1) = 2.0 * (s[static_cast<size_t>(i)] - s[0]).transpose();
    (*b)(i - 1) = r[0] * r[0] -
                  r[static_cast<size_t>(i)] * r[static_cast<size_t>(i)] +
                  s[static_cast<size_t>(i)].squaredNorm() - s[0].squaredNorm();
  }
  return n - 1;
}

// x = reference + A+ (b - A reference), A+ by SVD with a relative cut-off.
template <typename MatA, typename VecB>
Eigen::Vector3d AnchoredSolve(const MatA& a, const VecB& b,
                              const Eigen::Vector3d& reference,
                              bool* rank_deficient) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(
      a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  const double cut = sv.size() > 0 ? sv(0) * 1e-6 : 0.0;
  Eigen::Vector3d dx = Eigen::Vector3d::Zero();
  const Eigen::VectorXd residual = b - a * reference;
  int rank = 0;
  for (int k = 0; k < sv.size(); ++k) {
    if (sv(k) <= cut || sv(k) <= 0) continue;
    ++rank;
    dx += svd.matrixV().col(k) * (svd.matrixU().col(k).dot(residual) / sv(k));
  }
  if (rank_deficient) *rank_deficient = rank < 3;
  return reference + dx;
}

}  // namespace

bool InverseByAdjugate(const Eigen::Matrix3d& m, Eigen::Matrix3d* inverse) {
  Eigen::Matrix3d adj;
  adj(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  adj(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
  adj(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  adj(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
  adj(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
  adj(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
  adj(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
  adj(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
  adj(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  const double det =
      m(0, 0) * adj(0, 0) + m(0, 1) * adj(1, 0) + m(0, 2) * adj(2, 0);
  const double scale = m.cwiseAbs().maxCoeff();
  if (!(std::abs(det) > 1e-12 * scale * scale * scale) || !std::isfinite(det))
    return false;
  *inverse = adj / det;
  return true;
}

double RangeCost(std::span<const Eigen::Vector3d> sensors,
                 std::span<const double> ranges, const Eigen::Vector3d& x) {
  double f = 0;
  for (size_t i = 0; i < sensors.size() && i < ranges.size(); ++i) {
    const double e = (x - sensors[i]).norm() - ranges[i];
    f += e * e;
  }
  return f;
}

namespace {

// The rows of eq. 3.14 of one set of views.
struct LinearSystem {
  Eigen::Matrix<double, kMaxViews, 3> a;
  Eigen::Matrix<double, kMaxViews, 1> b;
  int m = 0;
};

// Clears the summary and linearises; false (rank deficient: the caller
// returns its reference) with fewer than two views.
bool Prepare(std::span<const Eigen::Vector3d> sensors,
             std::span<const double> ranges, TrilaterationSummary& s,
             LinearSystem* system) {
  s = TrilaterationSummary();
  system->m = Linearize(sensors, ranges, &system->a, &system->b);
  if (system->m < 1) {
    s.rank_deficient = true;
    return false;
  }
  return true;
}

// A closed-form estimate's summary: one step, converged, its cost.
Eigen::Vector3d Closed(std::span<const Eigen::Vector3d> sensors,
                       std::span<const double> ranges, const Eigen::Vector3d& x,
                       int iterations, TrilaterationSummary& s) {
  s.converged = true;
  s.iterations = iterations;
  s.final_cost = RangeCost(sensors, ranges, x);
  return x;
}

}  // namespace

Eigen::Vector3d TrilaterateLinear(std::span<const Eigen::Vector3d> sensors,
                                  std::span<const double> ranges,
                                  const Eigen::Vector3d& reference,
                                  TrilaterationSummary* summary) {
  TrilaterationSummary local;
  TrilaterationSummary& s = summary ? *summary : local;
  LinearSystem system;
  if (!Prepare(sensors, ranges, s, &system)) return reference;
  const auto& [a, b, m] = system;
  Eigen::Vector3d x;
  // Eq. 3.19-3.20 when A^T A is well conditioned.
  const Eigen::Matrix3d ata = a.topRows(m).transpose() * a.topRows(m);
  Eigen::Matrix3d inv;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(
      ata, Eigen::EigenvaluesOnly);
  const double cond =
      eig.eigenvalues()(2) / std::max(eig.eigenvalues()(0), 1e-300);
  if (m >= 3 && cond < 1e8 && InverseByAdjugate(ata, &inv)) {
    x = inv * (a.topRows(m).transpose() * b.head(m));
  } else {
    x = AnchoredSolve(a.topRows(m), b.head(m), reference, &s.rank_deficient);
  }
  return Closed(sensors, ranges, x, 1, s);
}

Eigen::Vector3d TrilaterateGeometric(std::span<const Eigen::Vector3d> sensors,
                                     std::span<const double> ranges,
                                     const Eigen::Vector3d& reference,
                                     TrilaterationSummary* summary) {
  TrilaterationSummary local;
  TrilaterationSummary& s = summary ? *summary : local;
  LinearSystem system;
  if (!Prepare(sensors, ranges, s, &system)) return reference;
  const auto& [a, b, m] = system;
  if (m < 3) {
    return Closed(
        sensors, ranges,
        AnchoredSolve(a.topRows(m), b.head(m), reference, &s.rank_deficient), 1,
        s);
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int c = 0; c < m; ++c) {
    for (int d = c + 1; d < m; ++d) {
      for (int e = d + 1; e < m; ++e) {
        // Eq. 3.16: the 3 x 3 system of rows c, d, e, by Gaussian
        // elimination with partial pivoting.
        Eigen::Matrix3d g;
        g << a.row(c), a.row(d), a.row(e);
        const Eigen::Vector3d rhs(b(c), b(d), b(e));
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(g);
        Eigen::Vector3d x;
        if (lu.rank() == 3 &&
            std::abs(lu.determinant()) > 1e-9 * g.cwiseAbs().maxCoeff()) {
          x = lu.solve(rhs);
        } else {
          bool deficient = false;
          x = AnchoredSolve(g, rhs, reference, &deficient);
          s.rank_deficient = s.rank_deficient || deficient;
        }
        sum += x;
        ++count;
      }
    }
  }
  return Closed(sensors, ranges, sum / count, count, s);  // eq. 3.17
}

Eigen::Vector3d TrilaterateNls(std::span<const Eigen::Vector3d> sensors,
                               std::span<const double> ranges,
                               const Eigen::Vector3d& reference,
                               const NlsOptions& options,
                               TrilaterationSummary* summary) {
  TrilaterationSummary local;
  TrilaterationSummary& s = summary ? *summary : local;
  TrilaterationSummary init;
  Eigen::Vector3d x = TrilaterateLinear(sensors, ranges, reference, &init);
  s = TrilaterationSummary();
  s.rank_deficient = init.rank_deficient;
  const size_t n = std::min(sensors.size(), ranges.size());
  double current = RangeCost(sensors, ranges, x);
  for (int k = 0; k < options.max_iterations; ++k) {
    // Eq. 3.27-3.29: with d_i = x - s_i and f_i + r_i = |d_i|,
    // J^T J = sum d_i d_i^T / |d_i|^2 and J^T f = sum d_i f_i / |d_i|.
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtf = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d d = x - sensors[i];
      const double dist = d.norm();
      if (dist < 1e-12) continue;
      const double f = dist - ranges[i];
      jtj.noalias() += d * d.transpose() / (dist * dist);
      jtf += d * (f / dist);
    }
    // Eq. 3.26 with the adjugate inverse (3.30) when J^T J is well
    // conditioned. Sensors at one height leave it near-singular for points
    // near their plane (the ranges say nothing about the vertical there);
    // then, as the thesis prescribes for eq. 3.20, the step is taken by
    // SVD in the directions the ranges do determine.
    Eigen::Matrix3d inv;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(jtj);
    const Eigen::Vector3d& lambda = eig.eigenvalues();
    Eigen::Vector3d step;
    if (lambda(0) > 1e-3 * lambda(2) && InverseByAdjugate(jtj, &inv)) {
      step = inv * jtf;
    } else if (lambda(2) > 0) {
      step.setZero();
      for (int e = 0; e < 3; ++e) {
        if (lambda(e) > 1e-3 * lambda(2)) {
          const Eigen::Vector3d v = eig.eigenvectors().col(e);
          step += v * (v.dot(jtf) / lambda(e));
        }
      }
      s.rank_deficient = true;
    } else {
      s.iterations = k;
      s.final_cost = current;
      return x;
    }
    const Eigen::Vector3d next = x - step;
    const double cost = RangeCost(sensors, ranges, next);
    s.iterations = k + 1;
    if (cost > current) {
      // Algorithm 7 would keep a step that made F worse and stop; keep the
      // better point instead (the stopping rule, eq. 3.31, is the same).
      s.converged = true;
      break;
    }
    const double last = current;
    x = next;
    current = cost;
    if (last - current < options.c_threshold) {  // eq. 3.31
      s.converged = true;
      break;
    }
  }
  s.final_cost = current;
  return x;
}

}  // namespace trimo
