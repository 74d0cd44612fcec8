#pragma once

#include <functional>
#include <string>
#include <vector>

#include "trimo/eval/table.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/skeleton/tracker_statistics.h"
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
  // Evaluations of given files (realism): recordings or NTU files.
  std::vector<std::string> files;
  // consistency: a calibration file for the recording's sensors.
  std::string calibration;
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

// Silent failures across seeds x motions x rigs: per run the fused MAE,
// the left/right joints against the truth and its mirror (a mirrored
// session), and the wand calibration's worst sensor pose with the person
// walking in view; a summary per rig (median and worst MAE, mirrored runs,
// calibrations off). `sets`: seeds per motion (default 10).
StatusOr<EvalTable> EvalSweep(const EvalOptions& options);

// The live pipeline's time alignment: the fused MAE (all joints, and
// wrists and ankles) of the CMU walk with the sensors' own capture phases
// against the same seeds triggered together, aligned, with a look-ahead
// and as captured; thesis4 and ring8 (--rig for one); `sets`: seeds
// (default 8).
StatusOr<EvalTable> EvalAlignment(const EvalOptions& options);

// Joint angles and gait: per motion (the CMU walks, the circular walk, arm
// swing; --motion for one) and rig (thesis3, thesis4, ring8), the RMSE of
// each angle from the inverse kinematics on trimo's fusion and on the
// thesis's nls against the same on the true joints, the knees and elbows
// also against the true segments' angle, and the gait parameters against
// the true joints' gait.
StatusOr<EvalTable> EvalKinematics(const EvalOptions& options);

// The scenario the session evaluations start from: the options' scenario
// file (or thesis4 with nobody), their seed and rig.
StatusOr<Scenario> BaseScenario(const EvalOptions& options);

// Simulator realism: per sensor stream, the tracker statistics of
// skeleton/tracker_statistics.h (jitter, jumps, bone-length std, Inferred
// share) beside real Kinect v2 recordings' figures, with a verdict against
// the targets. With files: each recording's sensors and each NTU file;
// without: the simulator's reference sessions (static and arm_swing, the
// thesis's 3- and 4-sensor layouts at 3 m).
StatusOr<EvalTable> EvalRealism(const EvalOptions& options);

// The tracker's systematic errors on the simulator beside real Kinect v2
// figures (skeleton/tracker_bias.h): a side view's and a 45-degree view's
// skeleton turn in NTU RGB+D's three-camera layout, the Inferred share per
// view, a front view's gain on a torso rotation's shoulder and hip lines,
// and the residual after a rigid fit and a constant offset per joint by
// joint class (KERAAL's measures), each with its target.
StatusOr<EvalTable> EvalBias(const EvalOptions& options);
// The range a measure (a row key of EvalRealism) must fall in to match the
// real recordings: a factor 1.5 around their range, a factor 2 for jump
// shares (0.2 percentage points where the real share is under 0.1 %).
struct RealismTarget {
  double low = 0, high = 0;
};
RealismTarget RealismTargetFor(const std::string& key,
                               SensorModel model = SensorModel::kKinectV2);

// One row of EvalRealism for a stream's statistics.
nlohmann::json RealismRow(const std::string& source, const std::string& sensor,
                          const TrackerStatistics& stats,
                          SensorModel model = SensorModel::kKinectV2);

// The realism reference session: one person playing `motion` at the
// origin, `sensors` sensors on a ring of `radius_m` at 1 m height looking at
// (0, 1, 0); every sensor's frames in capture order.
StatusOr<std::vector<std::vector<BodyFrame>>> SimulateRealismSession(
    const std::string& motion, int sensors, double radius_m, double seconds,
    uint64_t seed, const SimulationParams& params);

// Faults injected into real `trimo` processes on loopback (client kills
// and restarts, a server SIGKILL and restart, network stalls through a
// delaying proxy, idle and slow peers, unauthenticated floods and wrong
// tokens, a server out of descriptors, a half-open connection, a sensor
// with the token misbehaving, the viewer read from elsewhere, hostile
// files, a client clock jumping +-1 h): per fault
// a healthy client's frames sent and recorded, fused frames, the server's
// peak memory and the time until a client streams again, and whether it
// passes. `sets`: client kills (default 50). Must run as `trimo` (it
// starts /proc/self/exe).
StatusOr<EvalTable> EvalFaults(const EvalOptions& options);
// Wand calibration with the wand found by the clients (at 15 and 10 Hz)
// and by the server in their depth frames at 5 and 10 Hz, live on loopback,
// thesis4 and ring8 (--rig for one): pose errors, the server's CPU while
// waving, body frames' lateness. --seconds: the waving (default 20).
StatusOr<EvalTable> EvalDepthCalibration(const EvalOptions& options);

// Why the wand's floor marks are missed: one simulated user per run (the
// marks, then waving) with each cause a live session meets put in turn (a
// walker, a loaded client, a clock known late, a hurried user); per cause
// the runs whose marks were found and right, and why each missed mark was
// missed. thesis4 and ring8 (--rig for one), --sets runs (default 6).
StatusOr<EvalTable> EvalFloorMarks(const EvalOptions& options);

// How well a recording's views agree, without ground truth
// (report/view_consistency.h): per pair of sensors and per joint the
// distance between the same joint seen by two sensors after the
// calibration (options.calibration, else the recording's poses) beside
// what the pair's best rigid fit leaves, and per sensor its share of the
// session in view and its calibration's uncertainty. options.files: the
// one recording.
StatusOr<EvalTable> EvalConsistency(const EvalOptions& options);

// Import of body trackers' files: a two-person session (thesis4, 60 s by
// default) written as Azure Kinect JSON, NTU and body CSV per sensor,
// imported with clocks from the motion or shared, calibrated from people
// and fused; per format the time taken, the clock offsets' error, the
// calibration's and the MAE beside the same session as trimo recorded it.
StatusOr<EvalTable> EvalImport(const EvalOptions& options);

}  // namespace trimo
