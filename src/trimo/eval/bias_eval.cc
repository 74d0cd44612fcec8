// The tracker's systematic errors (skeleton/tracker_bias.h) on the
// simulator, beside the real Kinect v2 figures they were modelled on: a
// side view's skeleton turned toward its sensor (NTU RGB+D's layout), a
// torso rotation's gain (KERAAL, front view), and the error left after a
// rigid fit and a constant offset per joint (KERAAL's fit).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "trimo/eval/evals.h"
#include "trimo/eval/keraal_measures.h"
#include "trimo/formats/keraal.h"
#include "trimo/sim/scenario.h"
#include "trimo/skeleton/tracker_bias.h"
#include "trimo/skeleton/tracker_statistics.h"
#include "trimo/util/quantile.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

constexpr double kDeg = M_PI / 180;

// One person playing `motion` at the origin facing +z, and a sensor 3 m
// away at 1 m height per angle (degrees about +y from the person's front),
// looking at (0, 1, 0). Each sensor's frames stamped with true time.
struct ViewedSession {
  Scene scene;
  std::vector<VirtualSensor> sensors;
  std::vector<std::vector<BodyFrame>> frames;
  std::vector<std::vector<int64_t>> t_true_ns;
};

StatusOr<ViewedSession> SimulateViews(const std::string& motion,
                                      const std::vector<double>& angles_deg,
                                      double seconds, uint64_t seed,
                                      const SimulationParams& params) {
  Scenario scenario;
  scenario.seconds = seconds;
  scenario.seed = seed;
  scenario.people = {PersonScenario{motion}};
  scenario.params = params;
  TRIMO_ASSIGN_OR_RETURN(Scene scene, BuildScene(scenario));
  ViewedSession s{std::move(scene), {}, {}, {}};
  uint32_t id = 1;
  for (double a : angles_deg) {
    VirtualSensor v;
    v.id = id++;
    const Eigen::Vector3d at(3 * std::sin(a * kDeg), 1.0,
                             3 * std::cos(a * kDeg));
    v.world_from_sensor = LookAt(at, Eigen::Vector3d(0, 1.0, 0));
    SensorSimulator sim(v, params, seed);
    std::vector<SimulatedBodyFrame> out;
    sim.RunUntil(s.scene, SecondsToNanos(seconds), &out);
    s.sensors.push_back(v);
    s.frames.emplace_back();
    s.t_true_ns.emplace_back();
    for (SimulatedBodyFrame& f : out) {
      f.frame.t_client_ns = f.t_true_ns;
      s.t_true_ns.back().push_back(f.t_true_ns);
      s.frames.back().push_back(std::move(f.frame));
    }
  }
  return s;
}

// A row: a measure of a simulated source, its real figure and the target.
nlohmann::json Row(const std::string& measure, const std::string& source,
                   double value, const std::string& real, double low,
                   double high) {
  return {{"measure", measure},
          {"source", source},
          {"value", value},
          {"real", real},
          {"target", fmt::format("{:g} to {:g}", low, high)},
          {"verdict", value >= low && value <= high ? "ok" : "off"}};
}

// KERAAL's residual after the fit, by joint class: RMS, faster than 1 s,
// autocorrelation time, share over 100 mm (README of the sample).
struct RealResidual {
  const char* name;
  double rms_mm, fast_mm, autocorrelation_s, over_share;
};
constexpr RealResidual kRealResidual[] = {{"trunk", 30, 15, 0.5, 0.06},
                                          {"limb", 24, 15, 0.35, 0.06},
                                          {"extremity", 29, 20, 0.2, 0.08}};

// The length of one KERAAL exercise recording.
constexpr double kKeraalExerciseS = 6.4;

std::vector<FitResidual> FitResidualBySegment(
    const std::vector<OptionalJoints>& tracker,
    const std::vector<JointPositions>& reference,
    const std::vector<JointRotations>& rotation, double rate_hz,
    double segment_s) {
  const size_t n = static_cast<size_t>(std::lround(segment_s * rate_hz));
  std::vector<FitResidual> out;
  for (size_t begin = 0; begin + n <= tracker.size(); begin += n) {
    const auto first = static_cast<std::ptrdiff_t>(begin);
    const auto last = static_cast<std::ptrdiff_t>(begin + n);
    out.push_back(MeasureFitResidual(
        {tracker.begin() + first, tracker.begin() + last},
        {reference.begin() + first, reference.begin() + last},
        {rotation.begin() + first, rotation.begin() + last}, rate_hz));
  }
  return out;
}

// The segments pooled: RMS by their mean square and shares weighted by
// samples, the segments' median autocorrelation time.
ResidualClass PooledClass(const std::vector<FitResidual>& parts, size_t c) {
  ResidualClass pooled;
  double sq = 0, fast_sq = 0, over = 0;
  std::vector<double> lags;
  for (const FitResidual& p : parts) {
    const ResidualClass& r = p.classes[c];
    const double w = static_cast<double>(r.samples);
    sq += w * r.rms_m * r.rms_m;
    fast_sq += w * r.fast_rms_m * r.fast_rms_m;
    over += w * r.over_100mm_share;
    pooled.samples += r.samples;
    lags.push_back(r.autocorrelation_s);
  }
  if (pooled.samples == 0) return pooled;
  const double n = static_cast<double>(pooled.samples);
  pooled.rms_m = std::sqrt(sq / n);
  pooled.fast_rms_m = std::sqrt(fast_sq / n);
  pooled.over_100mm_share = over / n;
  pooled.autocorrelation_s = Median(std::move(lags));
  return pooled;
}

// The residual's rows of one source against KERAAL's figures.
void AddResidualRows(const std::string& source,
                     const std::array<ResidualClass, 3>& classes,
                     EvalTable* table) {
  for (size_t c = 0; c < 3; ++c) {
    const RealResidual& real = kRealResidual[c];
    const ResidualClass& rc = classes[c];
    const std::string name = real.name;
    table->rows.push_back(Row(name + ": residual RMS, mm", source,
                              1000 * rc.rms_m, fmt::format("{:g}", real.rms_mm),
                              real.rms_mm / 1.5, real.rms_mm * 1.5));
    table->rows.push_back(Row(name + ": faster than 1 s, mm", source,
                              1000 * rc.fast_rms_m,
                              fmt::format("{:g}", real.fast_mm),
                              real.fast_mm / 1.5, real.fast_mm * 1.5));
    table->rows.push_back(
        Row(name + ": autocorrelation time, s", source, rc.autocorrelation_s,
            fmt::format("{:g}", real.autocorrelation_s),
            real.autocorrelation_s / 1.5, real.autocorrelation_s * 1.5));
    table->rows.push_back(Row(name + ": share over 100 mm", source,
                              rc.over_100mm_share,
                              fmt::format("{:g}", real.over_share),
                              real.over_share / 1.5, real.over_share * 1.5));
  }
}

// A gain's row where the reference turns far enough to tell one (20
// degrees) and the two turn together (|r| of 0.8 or more: a side bend
// tilts a line, and its horizontal angle then swings without a turn);
// else a note.
void AddGainRow(const std::string& measure, const std::string& source,
                const std::optional<TurnGain>& gain, const std::string& real,
                double low, double high, EvalTable* table) {
  if (!gain || gain->reference_range_deg < 20) {
    table->notes.push_back(fmt::format(
        "{}: {} not measured: the reference turns {:.0f} degrees (at least "
        "20 tell a gain)",
        source, measure, gain ? gain->reference_range_deg : 0.0));
    return;
  }
  if (std::abs(gain->correlation) < 0.8) {
    table->notes.push_back(fmt::format(
        "{}: {} not measured: the lines do not turn together (r {:.2f}, the "
        "reference over {:.0f} degrees)",
        source, measure, gain->correlation, gain->reference_range_deg));
    return;
  }
  table->rows.push_back(Row(measure, source, gain->gain, real, low, high));
  table->notes.push_back(
      fmt::format("{}: {}: the Kinect's line turns through {:.0f} degrees, the "
                  "reference's through {:.0f} (r {:.3f})",
                  source, measure, gain->tracker_range_deg,
                  gain->reference_range_deg, gain->correlation));
}

// (b) and (c) of the user's own Kinect and marker files in KERAAL's layout,
// each Kinect file paired with the marker file given in the same place
// among the marker files.
StatusOr<EvalTable> EvalKeraalFiles(const EvalOptions& options) {
  EvalTable table;
  table.name = "bias";
  table.title =
      "Tracker bias of the given Kinect v2 files against their marker "
      "clusters (KERAAL's layout) beside KERAAL's sample";
  table.columns = {{"measure", "measure"},   {"source", "file"},
                   {"value", "value", 1, 3}, {"real", "KERAAL's sample"},
                   {"target", "within"},     {"verdict", "verdict"}};
  std::vector<std::pair<std::string, TextFile>> kinect, markers;
  for (const std::string& path : options.files) {
    TRIMO_ASSIGN_OR_RETURN(TextFile file, TextFile::Read(path));
    TRIMO_ASSIGN_OR_RETURN(const KeraalLayout layout, KeraalLayoutOf(file));
    (layout == KeraalLayout::kKinect ? kinect : markers)
        .emplace_back(std::filesystem::path(path).filename().string(),
                      std::move(file));
  }
  if (kinect.size() != markers.size()) {
    return InvalidArgumentError(fmt::format(
        "{} Kinect files and {} marker files: give them in pairs (each "
        "Kinect file with the marker file recorded with it, in the same "
        "order)",
        kinect.size(), markers.size()));
  }
  for (size_t i = 0; i < kinect.size(); ++i) {
    TRIMO_ASSIGN_OR_RETURN(const auto k, ParseKeraalKinect(kinect[i].second));
    TRIMO_ASSIGN_OR_RETURN(auto m, ParseKeraalMarkers(markers[i].second));
    auto measured = MeasureKeraalPair(k, std::move(m));
    if (!measured.ok()) {
      return Status(measured.status().code(),
                    fmt::format("{} with {}: {}", kinect[i].first,
                                markers[i].first, measured.status().message()));
    }
    const std::string& source = kinect[i].first;
    const KeraalAlignment& a = measured->alignment;
    table.notes.push_back(fmt::format(
        "{} with {}: {} Kinect frames paired, {:.4f} marker frames per Kinect "
        "frame from marker frame {:+.2f} (the hands' distance apart "
        "correlates {:.3f}){}{}",
        source, markers[i].first, a.frames, a.marker_frames_per_kinect_frame,
        a.offset_marker_frames, a.correlation,
        measured->left_arm_clusters_swapped
            ? "; the left forearm and arm clusters taken as swapped"
            : "",
        measured->right_arm_clusters_swapped
            ? "; the right forearm and arm clusters taken as swapped"
            : ""));
    AddGainRow("shoulder line's turn: gain on the shoulder clusters' line",
               source, measured->shoulders_on_shoulder_clusters, "0.60", 0.4,
               0.9, &table);
    AddGainRow("shoulder line's turn: gain on the chest cluster", source,
               measured->shoulders_on_chest, "0.71", 0.47, 1.07, &table);
    AddGainRow("hip line's turn: gain on the hips cluster", source,
               measured->hips_on_hips_cluster, "0.88", 0.59, 1.32, &table);
    AddResidualRows(source, measured->residual.classes, &table);
    if (options.progress)
      options.progress(static_cast<double>(i + 1) /
                       static_cast<double>(kinect.size()));
  }
  table.notes.push_back(
      "Gain: the least-squares slope of the Kinect line's horizontal angle "
      "(brought into the lab by the fit) on the markers'. Residual: after one "
      "rigid transform and a constant offset per joint in its cluster's "
      "frame, fitted over the whole file, samples over 100 mm left out of the "
      "fit and counted (tracker_bias.h). Within: a factor 1.5 around "
      "KERAAL's sample.");
  return table;
}

}  // namespace

StatusOr<EvalTable> EvalBias(const EvalOptions& options) {
  if (!options.files.empty()) return EvalKeraalFiles(options);
  EvalTable table;
  table.name = "bias";
  const double seconds = options.seconds > 0 ? options.seconds : 30;
  table.title = fmt::format(
      "Tracker bias and hard poses: the simulator ({} s, seed {}) beside "
      "real Kinect v2 (NTU RGB+D setup 1, KERAAL)",
      seconds, options.seed);
  table.columns = {{"measure", "measure"},   {"source", "simulated"},
                   {"value", "value", 1, 3}, {"real", "real Kinect v2"},
                   {"target", "target"},     {"verdict", "verdict"}};
  SimulationParams params;
  if (!options.scenario.empty()) {
    TRIMO_ASSIGN_OR_RETURN(const Scenario s, ReadScenario(options.scenario));
    params = s.params;
  }
  const std::vector<std::string> ntu_motions =
      options.motion.empty()
          ? std::vector<std::string>{"arm_swing", "crossed_legs"}
          : std::vector<std::string>{options.motion};
  const std::vector<std::string> keraal_motions =
      options.motion.empty()
          ? std::vector<std::string>{"torso_rotation", "flank_stretch",
                                     "arm_swing"}
          : std::vector<std::string>{options.motion};
  const size_t total = ntu_motions.size() + 2 * keraal_motions.size();
  size_t done = 0;
  auto step = [&] {
    if (options.progress)
      options.progress(static_cast<double>(++done) /
                       static_cast<double>(total));
  };

  // (a) NTU RGB+D setup 1: camera 3 in front of the person, camera 1 at
  // 45 degrees, camera 2 at 90 (the side); each fitted onto camera 1.
  for (const std::string& motion : ntu_motions) {
    TRIMO_ASSIGN_OR_RETURN(
        const ViewedSession s,
        SimulateViews(motion, {45, 90, 0}, seconds, options.seed, params));
    const std::string source = motion + ", NTU layout";
    struct Pair {
      size_t camera;
      const char* measure;
      const char* real;
      double low, high;
    };
    const Pair pairs[] = {
        {1, "side view (camera 2) onto camera 1: deg short of 45",
         "18.5 (26.5 fitted); 21 seated", 15, 25},
        {2, "45-deg view (camera 3) onto camera 1: deg short of 45",
         "-1.5 (46.5 fitted); 11 seated", 0, 12}};
    for (const Pair& p : pairs) {
      const Eigen::Matrix3d cam1_from_cam =
          (s.sensors[0].world_from_sensor.Inverse() *
           s.sensors[p.camera].world_from_sensor)
              .RotationMatrix();
      const auto turn =
          MeasureViewTurn(s.frames[p.camera], s.frames[0], cam1_from_cam);
      if (!turn) {
        table.notes.push_back(
            fmt::format("{}: camera {} shares too few tracked joints with "
                        "camera 1",
                        source, p.camera + 1));
        continue;
      }
      table.rows.push_back(
          Row(p.measure, source, turn->short_deg, p.real, p.low, p.high));
    }
    const struct {
      size_t camera;
      const char* name;
      double real;
    } views[] = {{1, "side", 0.31}, {0, "45-deg", 0.06}, {2, "front", 0.03}};
    for (const auto& v : views) {
      table.rows.push_back(
          Row(fmt::format("Inferred share, {} view", v.name), source,
              MeasureTrackerStream(s.frames[v.camera]).inferred_share,
              fmt::format("{:g}", v.real), v.real / 2,
              std::max(v.real * 2, v.real + 0.03)));
    }
    step();
  }

  // (b) and (c): one sensor 3 m in front, KERAAL's layout; the reference is
  // the truth (the real figures are against marker clusters).
  for (const std::string& motion : keraal_motions) {
    TRIMO_ASSIGN_OR_RETURN(
        const ViewedSession s,
        SimulateViews(motion, {0}, seconds, options.seed, params));
    const std::string source = motion + ", front view";
    const VirtualSensor& sensor = s.sensors[0];
    std::vector<double> k_sh, t_sh, k_hip, t_hip;
    std::vector<OptionalJoints> tracker;
    std::vector<JointPositions> reference;
    std::vector<JointRotations> rotation;
    using J = JointType;
    for (size_t k = 0; k < s.frames[0].size(); ++k) {
      const BodyFrame& f = s.frames[0][k];
      if (f.bodies.empty()) continue;
      const JointPositions truth =
          s.scene.PoseInWorld(0, NanosToSeconds(s.t_true_ns[0][k]));
      const auto& joints = f.bodies.front().joints;
      auto world = [&](J j) {
        return Eigen::Vector3d(sensor.world_from_sensor *
                               joints[Index(j)].position_in_sensor);
      };
      auto tracked = [&](J j) {
        return joints[Index(j)].state == TrackingState::kTracked;
      };
      if (tracked(J::kShoulderLeft) && tracked(J::kShoulderRight)) {
        k_sh.push_back(HorizontalLineAngle(world(J::kShoulderLeft),
                                           world(J::kShoulderRight)));
        t_sh.push_back(HorizontalLineAngle(truth[Index(J::kShoulderLeft)],
                                           truth[Index(J::kShoulderRight)]));
      }
      if (tracked(J::kHipLeft) && tracked(J::kHipRight)) {
        k_hip.push_back(
            HorizontalLineAngle(world(J::kHipLeft), world(J::kHipRight)));
        t_hip.push_back(HorizontalLineAngle(truth[Index(J::kHipLeft)],
                                            truth[Index(J::kHipRight)]));
      }
      OptionalJoints seen;
      for (int j = 0; j < kJointCount; ++j) {
        if (joints[j].state == TrackingState::kTracked)
          seen[j] = joints[j].position_in_sensor;
      }
      tracker.push_back(seen);
      reference.push_back(truth);
      rotation.push_back(KeraalSegmentFrames(truth));
    }
    if (motion == "torso_rotation") {
      const auto sh = MeasureTurnGain(k_sh, t_sh);
      const auto hip = MeasureTurnGain(k_hip, t_hip);
      if (sh)
        table.rows.push_back(Row("shoulder line's turn: gain", source, sh->gain,
                                 "0.60-0.71 (r 0.985)", 0.55, 0.75));
      if (hip)
        table.rows.push_back(
            Row("hip line's turn: gain", source, hip->gain, "0.88", 0.8, 0.95));
    }
    step();
    // Fitted per 6.4 s, as KERAAL's exercises are, and pooled: a fit over a
    // longer record would leave more of the slow errors in.
    // Each joint's offset in its segment's frame, as against KERAAL's
    // clusters.
    const std::vector<FitResidual> parts =
        FitResidualBySegment(tracker, reference, rotation,
                             params.timing.frame_rate_hz, kKeraalExerciseS);
    std::array<ResidualClass, 3> pooled;
    for (size_t c = 0; c < 3; ++c) pooled[c] = PooledClass(parts, c);
    AddResidualRows(source, pooled, &table);
    step();
  }
  table.notes.push_back(
      "View turn: a rigid (Kabsch) fit of one camera's skeletons onto "
      "camera 1's over the joints both track (trunk and limbs), frames "
      "paired by capture time; its angle short of the true relative "
      "rotation. The real side view is short by 18.5 deg with a person "
      "jumping and facing camera 3, by 21 (and the 45-deg view by 11) with "
      "a person seated reading.");
  table.notes.push_back(
      "Gain: the least-squares slope of the tracked line's horizontal angle "
      "on the true line's. Residual: after one rigid transform and a "
      "constant offset per joint in its segment's frame (the segment "
      "KERAAL's cluster for it sits on) fitted per 6.4 s (a KERAAL "
      "exercise's length) and pooled, samples over 100 mm left out of the fit "
      "and "
      "counted (tracker_bias.h). Real residuals are against marker "
      "clusters on skin and clothing: upper bounds. Targets: a factor 1.5 "
      "around each real figure.");
  return table;
}

}  // namespace trimo
