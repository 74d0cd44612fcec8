#pragma once

#include <Eigen/Core>
#include <span>

#include "trimo/util/status.h"

namespace trimo {

// The thesis's trilateration (section 3.5): each sensor i at s_i reports
// only a range r_i = |joint - s_i|; the joint is where the spheres meet.
// These are the named baselines trimo's own fusion is measured against.
//
// Where the thesis is silent: ranges from sensors that all stand at one
// height cannot tell a point above their plane from its mirror below (the
// linear system of eq. 3.14 then has rank 2). Every solver here takes a
// `reference` point - in trimo, the mean of the views' world points the
// ranges came from - and resolves directions the equations leave free
// from it: the minimum-norm correction x = reference + A+ (b - A
// reference), with A+ by SVD (eq. 3.20's fallback).

// What a solver did. Solvers never abort on bad data.
struct TrilaterationSummary {
  bool converged = false;
  int iterations = 0;
  double final_cost = 0;        // F = sum_i (|x - s_i| - r_i)^2, m^2 (eq. 3.22)
  bool rank_deficient = false;  // the linear system did not fix all 3 axes
};

// The most views any fusion takes (16 sensors, with room to spare).
inline constexpr int kMaxViews = 32;

// Linear least squares (eq. 3.18-3.20) on the system linearized against
// the first sensor (eq. 3.12-3.14): 2 (s_i - s_1) . x = r_1^2 - r_i^2 +
// |s_i|^2 - |s_1|^2, i = 2..n. Normal equations when A^T A is well
// conditioned, SVD otherwise. Needs n >= 2 views.
Eigen::Vector3d TrilaterateLinear(std::span<const Eigen::Vector3d> sensors,
                                  std::span<const double> ranges,
                                  const Eigen::Vector3d& reference,
                                  TrilaterationSummary* summary = nullptr);

// The geometric method (eq. 3.16-3.17): Gaussian elimination on every
// triple of the n - 1 linearized equations, and the mean of the C(n-1, 3)
// solutions. With fewer than 3 equations (3 sensors), or for a singular
// triple, the triple's solution is the reference-anchored one above.
Eigen::Vector3d TrilaterateGeometric(std::span<const Eigen::Vector3d> sensors,
                                     std::span<const double> ranges,
                                     const Eigen::Vector3d& reference,
                                     TrilaterationSummary* summary = nullptr);

struct NlsOptions {
  // Stop when F improves by less than this between iterations (eq. 3.31),
  // m^2. The thesis chose 1e-4.
  double c_threshold = 1e-4;
  int max_iterations = 100;

  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// Nonlinear least squares by Gauss-Newton (eq. 3.21-3.31, algorithm 7):
// R_{k+1} = R_k - (J^T J)^-1 J^T f with J^T J and J^T f summed as eq.
// 3.27-3.29 and the 3 x 3 inverse by the adjugate (eq. 3.30), started from
// TrilaterateLinear. When J^T J is poorly conditioned (smallest eigenvalue
// below 1e-3 of the largest) the step is taken by SVD in the determined
// directions only, as eq. 3.20 does for the linear system. A step that
// makes F worse is not taken (algorithm 7 would keep it, then stop).
Eigen::Vector3d TrilaterateNls(std::span<const Eigen::Vector3d> sensors,
                               std::span<const double> ranges,
                               const Eigen::Vector3d& reference,
                               const NlsOptions& options = {},
                               TrilaterationSummary* summary = nullptr);

// Sum of squared range residuals, eq. 3.22.
double RangeCost(std::span<const Eigen::Vector3d> sensors,
                 std::span<const double> ranges, const Eigen::Vector3d& x);

// Inverse of a 3 x 3 matrix by its adjugate (eq. 3.30); false if the
// determinant is (near) zero.
bool InverseByAdjugate(const Eigen::Matrix3d& m, Eigen::Matrix3d* inverse);

}  // namespace trimo
