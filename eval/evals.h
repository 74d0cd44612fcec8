#pragma once

#include <functional>
#include <string>

#include "eval/table.h"
#include "trimo/util/status.h"

namespace trimo {

// Options every evaluation takes (each uses what applies to it).
struct EvalOptions {
  uint64_t seed = 1;
  std::string rig;     // empty: the evaluation's own default
  std::string motion;  // empty: the evaluation's own default
  double seconds = 0;  // empty (0): the evaluation's own default
  int sets = 0;        // Monte Carlo sets; 0: the evaluation's default
  // Session evaluations: a scenario file to start from (its error model,
  // rig, people); the options above override it.
  std::string scenario;
  // Told the fraction done, for long evaluations (may be empty).
  std::function<void(double)> progress;
};

// Thesis Table 3.1: Gauss-Newton's propagation error and time per solve
// against C_threshold, for three ranges of measurement error; and trimo's
// fusion on the same data.
StatusOr<EvalTable> EvalSolver(const EvalOptions& options);

// Thesis Table 4.2: a static point 2 m from 3, 4, 8 and 16 sensors; MAE
// and spread of each method beside the Cramer-Rao bound, for Gaussian
// errors and for the full Kinect error model.
StatusOr<EvalTable> EvalMethods(const EvalOptions& options);

// Thesis Table 4.3: per-joint MAE of the three thesis methods and trimo
// on walking motion.
StatusOr<EvalTable> EvalTracking(const EvalOptions& options);

// Thesis Table 4.1: arm and leg joints with and without occlusion
// compensation, the thesis's way and trimo's, on arm-swing and crossed-leg
// motion.
StatusOr<EvalTable> EvalOcclusion(const EvalOptions& options);

// Thesis Table 4.5's clock error: frame time stamps mapped to server time
// by the thesis's latest-exchange offset and by trimo's clock filter.
StatusOr<EvalTable> EvalSync(const EvalOptions& options);

// Self-calibration: the thesis's wand localization against distance and
// angle (figure 4.3) beside trimo's, and each sensor's pose error from the
// moving wand, the two-position method and people, with the fused MAE
// each calibration gives.
StatusOr<EvalTable> EvalCalibration(const EvalOptions& options);

}  // namespace trimo
