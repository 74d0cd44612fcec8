// Silent failures across seeds and motions: per run the fused skeleton's
// error, whether its left and right were the mirror of the truth, and the
// wand calibration's worst sensor with the person walking in view.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <tuple>

#include "trimo/calib/calibration.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/parallel.h"
#include "trimo/eval/simulated_session.h"
#include "trimo/fusion/people_tracker.h"
#include "trimo/sim/simulated_wand.h"
#include "trimo/skeleton/tracker_bias.h"
#include "trimo/util/data_dir.h"

namespace trimo {
namespace {

constexpr double kDeg = M_PI / 180;

// How well one fusion did on one run: the MAE over all joints, the fused
// shoulder line's and hip line's horizontal angle against the truth's (RMS
// over frames), and the share of fused joint samples over 10 cm off.
struct FusionScore {
  double mae_m = 0;
  double shoulder_turn_rms_deg = 0, hip_turn_rms_deg = 0;
  double over_10cm_share = 0;
};

// The fusions the sweep compares: trimo's; the same before it turned views
// back and learned their shifts (the views as reported); and the plain
// information-weighted mean of the views, without the robust reweighting
// either.
PeopleTracker::Options BeforeOptions() {
  PeopleTracker::Options o;
  o.fusion.facing_turn_shoulders_deg = 0;
  o.fusion.facing_turn_hips_deg = 0;
  o.view_shift_time_constant_s = 0;
  return o;
}
PeopleTracker::Options PlainOptions() {
  PeopleTracker::Options o = BeforeOptions();
  o.fusion.huber_k = 1e9;
  o.fusion.gate = 1e9;
  return o;
}

struct Run {
  std::string rig, motion;
  uint64_t seed = 0;
  FusionScore trimo, before, plain;
  // Each fusion's score with the prefix of its JSON fields.
  std::array<std::pair<std::string, const FusionScore*>, 3> Scores() const {
    return {{{"", &trimo}, {"before_", &before}, {"plain_", &plain}}};
  }
  double sided_mae_m = 0, mirrored_mae_m = 0;
  double mirrored_share = 0;
  int switches = 0;
  int ids = 0;
  double worst_position_m = 0, worst_rotation_deg = 0;
  // The calibration's error split in two: the world frame (the rigid
  // transform that best puts the calibrated sensors onto the true ones; from
  // the floor marks) and the sensors relative to each other (the worst
  // position left after that transform; from the waving).
  double frame_rotation_deg = 0, frame_translation_m = 0;
  double worst_relative_m = 0;
  std::string calibration_problem;
};

// The fused body against the truth at the instant it represents: into
// `out`, and the labelling's and the ids' measures into `run`.
void ScoreFusion(const SimulatedSession& s, double seconds,
                 const PeopleTracker::Options& options, FusionScore* out,
                 Run* run) {
  PeopleTracker tracker(options);
  double sum = 0, sided = 0, mirrored = 0;
  uint64_t n = 0;
  int frames = 0, mirrored_frames = 0;
  double shoulder_sq = 0, hip_sq = 0;
  int turn_frames = 0;
  uint64_t over_10cm = 0;
  std::set<uint64_t> ids;
  ForEachTick(s, seconds, [&](double t, const std::vector<BodyView>& views) {
    const std::vector<FusedPerson> people = tracker.Update(t, views);
    if (people.empty()) return;
    const FusedPerson& p = people.front();
    for (const FusedPerson& q : people) ids.insert(q.id);
    run->switches = std::max(run->switches, p.side_switches);
    const JointPositions truth = s.scene.PoseInWorld(0, t);
    double as_is = 0, mirror = 0;
    int sided_n = 0;
    for (int j = 0; j < kJointCount; ++j) {
      const FusedJoint& fj = p.body.joints[j];
      if (!fj.valid) continue;
      const double e = (fj.position - truth[j]).norm();
      sum += e;
      over_10cm += e > 0.1 ? 1 : 0;
      ++n;
      const JointType m = MirrorJoint(JointAt(j));
      if (m == JointAt(j)) continue;
      as_is += (fj.position - truth[j]).norm();
      mirror += (fj.position - truth[m]).norm();
      ++sided_n;
    }
    if (sided_n == 0) return;
    for (auto [l, r, sum_sq] :
         {std::tuple{JointType::kShoulderLeft, JointType::kShoulderRight,
                     &shoulder_sq},
          std::tuple{JointType::kHipLeft, JointType::kHipRight, &hip_sq}}) {
      if (!p.body.joints[l].valid || !p.body.joints[r].valid) continue;
      const double e =
          std::remainder(HorizontalLineAngle(p.body.joints[l].position,
                                             p.body.joints[r].position) -
                             HorizontalLineAngle(truth[l], truth[r]),
                         2 * M_PI);
      *sum_sq += e * e;
    }
    ++turn_frames;
    sided += as_is / sided_n;
    mirrored += mirror / sided_n;
    ++frames;
    mirrored_frames += mirror < as_is ? 1 : 0;
  });
  FusionScore& score = *out;
  score.mae_m = n ? sum / static_cast<double>(n) : 0;
  score.over_10cm_share =
      n ? static_cast<double>(over_10cm) / static_cast<double>(n) : 0;
  if (turn_frames > 0) {
    score.shoulder_turn_rms_deg = std::sqrt(shoulder_sq / turn_frames) / kDeg;
    score.hip_turn_rms_deg = std::sqrt(hip_sq / turn_frames) / kDeg;
  }
  run->sided_mae_m = frames ? sided / frames : 0;
  run->mirrored_mae_m = frames ? mirrored / frames : 0;
  run->mirrored_share =
      frames ? static_cast<double>(mirrored_frames) / frames : 0;
  run->ids = static_cast<int>(ids.size());
}

// The demo's wand session (a second of background, the three floor marks,
// then waving) with the person walking through the room meanwhile, each
// sensor's depth frames at 15 Hz searched by trimo's detector.
void ScoreCalibration(const Scenario& scenario, double wave_s, Run* run) {
  auto rig = LoadRig(scenario.rig);
  auto scene = BuildScene(scenario);
  if (!rig.ok() || !scene.ok()) {
    run->calibration_problem =
        (rig.ok() ? scene.status() : rig.status()).message();
    return;
  }
  WandSpec wand;
  wand.waved = true;
  wand.tip_centre = {0, 1.1, 0};
  wand.enter_s = 1.0;
  wand.AddFloorMarks(1.5);
  const double end_s = 1.5 + 3 * 1.5 + wave_s;
  wand.leave_s = end_s;
  scene->SetWand(wand);
  const RoomSpec room = RoomSpec::WithClutter();
  std::vector<std::vector<PointSample>> samples(rig->sensors.size());
  ParallelFor(rig->sensors.size(), [&](size_t k) {
    const VirtualSensor& s = rig->sensors[k];
    for (const auto& d :
         SimulateWandDetections(*scene, s, room, DepthNoiseParams(),
                                WandGeometry(), 0, end_s, 15, scenario.seed)) {
      if (d.detection.found) {
        samples[k].push_back({s.id, d.t_true_s, 0, d.detection.tip_in_sensor,
                              d.detection.quality});
      }
    }
  });
  std::vector<PointSample> all;
  for (const auto& v : samples) all.insert(all.end(), v.begin(), v.end());
  std::map<uint32_t, PinholeCamera> cameras;
  for (const VirtualSensor& s : rig->sensors) cameras[s.id] = s.camera;
  const auto c = CalibrateWithWand(all, cameras);
  if (!c.ok()) {
    run->calibration_problem = c.status().message();
    return;
  }
  if (c->world_frame != WorldFrame::kFloorMarks)
    run->calibration_problem = "no floor marks found";
  std::vector<Eigen::Vector3d> truth_points, calibrated_points;
  for (const VirtualSensor& s : rig->sensors) {
    const Rigid3& t = s.world_from_sensor;
    const Rigid3& e = c->Find(s.id)->world_from_sensor;
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1),
          Eigen::Vector3d(0, 1, 0)}) {
      truth_points.push_back(t * p);
      calibrated_points.push_back(e * p);
    }
  }
  const Rigid3 frame = FitRigid(truth_points, calibrated_points);
  run->frame_rotation_deg = RotationAngleBetween(frame, Rigid3()) / kDeg;
  run->frame_translation_m = frame.translation.norm();
  std::string per_sensor;
  for (const VirtualSensor& s : rig->sensors) {
    const SensorCalibration* sc = c->Find(s.id);
    run->worst_relative_m = std::max(
        run->worst_relative_m,
        ((frame * sc->world_from_sensor).translation - s.position()).norm());
    const double position =
        (sc->world_from_sensor.translation - s.position()).norm();
    const double rotation =
        RotationAngleBetween(sc->world_from_sensor, s.world_from_sensor) / kDeg;
    run->worst_position_m = std::max(run->worst_position_m, position);
    run->worst_rotation_deg = std::max(run->worst_rotation_deg, rotation);
    per_sensor += fmt::format(
        "{}sensor {}: {:.1f} mm {:.2f} deg, {} of {} "
        "matched samples outliers",
        per_sensor.empty() ? "" : "; ", s.id, 1000 * position, rotation,
        sc->outliers, sc->matched);
  }
  if (run->worst_position_m > 0.005 || run->worst_rotation_deg > 0.3) {
    run->calibration_problem = fmt::format(
        "world frame: {} ({:.2f} deg, {:.1f} mm off; the sensors "
        "relative to each other within {:.1f} mm); {}",
        c->world_frame_description, run->frame_rotation_deg,
        1000 * run->frame_translation_m, 1000 * run->worst_relative_m,
        per_sensor);
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

}  // namespace

StatusOr<EvalTable> EvalSweep(const EvalOptions& options) {
  EvalTable table;
  table.name = "sweep";
  table.title =
      "Seeds x motions x rigs: fused error, left/right against the mirrored "
      "labelling, and the wand calibration's worst sensor with the person "
      "walking in view";
  table.columns = {{"rig", "rig"},
                   {"motion", "motion"},
                   {"seed", "seed", 1, 0},
                   {"mae_m", "MAE cm", 100, 2},
                   {"before_mae_m", "before cm", 100, 2},
                   {"plain_mae_m", "plain cm", 100, 2},
                   {"shoulder_turn_rms_deg", "shoulders deg", 1, 2},
                   {"hip_turn_rms_deg", "hips deg", 1, 2},
                   {"before_shoulder_turn_rms_deg", "before deg", 1, 2},
                   {"over_10cm_share", "> 10 cm %", 100, 2},
                   {"before_over_10cm_share", "before %", 100, 2},
                   {"plain_over_10cm_share", "plain %", 100, 2},
                   {"sided_mae_m", "L/R cm", 100, 2},
                   {"mirrored_mae_m", "mirror cm", 100, 2},
                   {"mirrored_share", "mirrored %", 100, 1},
                   {"switches", "turns", 1, 0},
                   {"ids", "ids", 1, 0},
                   {"worst_position_error_m", "calib mm", 1000, 1},
                   {"worst_rotation_error_deg", "calib deg", 1, 2},
                   {"frame_rotation_deg", "frame deg", 1, 3},
                   {"worst_relative_m", "relative mm", 1000, 1},
                   {"verdict", "verdict"}};
  std::vector<std::string> rigs = {"thesis4", "ring8"};
  if (!options.rig.empty()) rigs = {options.rig};
  std::vector<std::string> motions = {
      (DataDir() / "mocap/cmu/35_01.amc").string(),
      (DataDir() / "mocap/cmu/131_01.bvh").string(),
      "walk_arm_swing",
      "arm_swing",
      "crossed_legs",
      "static"};
  if (!options.motion.empty()) motions = {options.motion};
  const int seeds = options.sets > 0 ? options.sets : 10;
  const double seconds = options.seconds > 0 ? options.seconds : 10;
  // The demo's wand session: 20 s from its start, 14 of them waving.
  const double wave_s = 14;
  TRIMO_ASSIGN_OR_RETURN(const Scenario base, BaseScenario(options));

  const size_t total =
      rigs.size() * motions.size() * static_cast<size_t>(seeds);
  size_t done = 0;
  std::map<std::string, std::vector<Run>> by_rig;
  for (const std::string& rig : rigs) {
    for (const std::string& motion : motions) {
      for (int k = 0; k < seeds; ++k) {
        Scenario scenario = base;
        scenario.rig = rig;
        scenario.seed = options.seed + static_cast<uint64_t>(k);
        scenario.seconds = seconds;
        scenario.people = {PersonScenario{motion}};
        TRIMO_ASSIGN_OR_RETURN(const SimulatedSession s,
                               SimulateSession(scenario));
        Run run;
        run.rig = rig;
        run.motion = std::filesystem::path(motion).filename().string();
        run.seed = scenario.seed;
        ScoreFusion(s, seconds, PeopleTracker::Options(), &run.trimo, &run);
        {
          Run other;  // its labelling measures are not shown
          ScoreFusion(s, seconds, BeforeOptions(), &run.before, &other);
          ScoreFusion(s, seconds, PlainOptions(), &run.plain, &other);
        }
        // Someone standing in place stands beside the floor marks while the
        // wand is waved (on the origin mark they would hide it, and the
        // calibration would say it found no floor marks).
        Scenario calibration_scenario = scenario;
        if (motion == "static" || motion == "arm_swing" ||
            motion == "crossed_legs") {
          calibration_scenario.people[0].position_xz = {-1.0, 0.0};
        }
        ScoreCalibration(calibration_scenario, wave_s, &run);
        by_rig[rig].push_back(run);
        if (options.progress)
          options.progress(static_cast<double>(++done) /
                           static_cast<double>(total));
      }
    }
  }
  for (const std::string& rig : rigs) {
    std::vector<double> maes;
    std::map<std::string, std::vector<double>> fusion_maes;
    std::map<std::string, double> shoulder_sq, hip_sq, over_10cm;
    int mirrored_runs = 0, calibration_failures = 0;
    double worst_mae = 0, worst_position = 0, worst_rotation = 0;
    double worst_frame = 0, worst_relative = 0;
    for (const Run& r : by_rig[rig]) {
      worst_frame = std::max(worst_frame, r.frame_rotation_deg);
      worst_relative = std::max(worst_relative, r.worst_relative_m);
      const bool mirrored = r.mirrored_share > 0.05;
      const bool calibration_bad = !r.calibration_problem.empty() ||
                                   r.worst_position_m > 0.005 ||
                                   r.worst_rotation_deg > 0.3;
      mirrored_runs += mirrored;
      calibration_failures += calibration_bad;
      maes.push_back(r.trimo.mae_m);
      for (const auto& [prefix, score] : r.Scores()) {
        fusion_maes[prefix].push_back(score->mae_m);
        shoulder_sq[prefix] +=
            score->shoulder_turn_rms_deg * score->shoulder_turn_rms_deg;
        hip_sq[prefix] += score->hip_turn_rms_deg * score->hip_turn_rms_deg;
        over_10cm[prefix] += score->over_10cm_share;
      }
      worst_mae = std::max(worst_mae, r.trimo.mae_m);
      worst_position = std::max(worst_position, r.worst_position_m);
      worst_rotation = std::max(worst_rotation, r.worst_rotation_deg);
      std::string verdict = "ok";
      if (mirrored) verdict = "mirrored";
      if (calibration_bad) {
        if (verdict == "ok")
          verdict = "calibration";
        else
          verdict += ", calibration";
      }
      nlohmann::json row = {{"rig", r.rig},
                            {"motion", r.motion},
                            {"seed", r.seed},
                            {"sided_mae_m", r.sided_mae_m},
                            {"mirrored_mae_m", r.mirrored_mae_m},
                            {"mirrored_share", r.mirrored_share},
                            {"switches", r.switches},
                            {"ids", r.ids},
                            {"worst_position_error_m", r.worst_position_m},
                            {"worst_rotation_error_deg", r.worst_rotation_deg},
                            {"frame_rotation_deg", r.frame_rotation_deg},
                            {"worst_relative_m", r.worst_relative_m},
                            {"verdict", verdict}};
      for (const auto& [prefix, score] : r.Scores()) {
        row[prefix + "mae_m"] = score->mae_m;
        row[prefix + "shoulder_turn_rms_deg"] = score->shoulder_turn_rms_deg;
        row[prefix + "hip_turn_rms_deg"] = score->hip_turn_rms_deg;
        row[prefix + "over_10cm_share"] = score->over_10cm_share;
      }
      table.rows.push_back(row);
      if (!r.calibration_problem.empty()) {
        table.notes.push_back(fmt::format("{} {} seed {}: {}", r.rig, r.motion,
                                          r.seed, r.calibration_problem));
      }
    }
    const double median = Median(maes);
    nlohmann::json summary = {
        {"rig", rig},
        {"motion", "all"},
        {"seed", fmt::format("{} runs", maes.size())},
        {"worst_position_error_m", worst_position},
        {"worst_rotation_error_deg", worst_rotation},
        {"frame_rotation_deg", worst_frame},
        {"worst_relative_m", worst_relative},
        {"worst_mae_m", worst_mae},
        {"worst_to_median", median > 0 ? worst_mae / median : 0},
        {"mirrored_runs", mirrored_runs},
        {"calibration_failures", calibration_failures},
        {"verdict", fmt::format("{} mirrored, {} calibrations off, worst MAE "
                                "{:.2f}x the median",
                                mirrored_runs, calibration_failures,
                                median > 0 ? worst_mae / median : 0)}};
    const double runs = static_cast<double>(std::max<size_t>(1, maes.size()));
    for (const auto& [prefix, v] : fusion_maes) {
      summary[prefix + "mae_m"] = Median(v);
      summary[prefix + "shoulder_turn_rms_deg"] =
          std::sqrt(shoulder_sq[prefix] / runs);
      summary[prefix + "hip_turn_rms_deg"] = std::sqrt(hip_sq[prefix] / runs);
      summary[prefix + "over_10cm_share"] = over_10cm[prefix] / runs;
    }
    table.rows.push_back(summary);
  }
  table.notes.insert(
      table.notes.begin(),
      {fmt::format(
          "Per run: {:.0f} s of body frames fused by trimo's people "
          "tracker with the true poses (MAE over all joints; L/R: "
          "the sided joints against the truth as labelled and "
          "mirrored; a run is mirrored when over 5 % of its frames "
          "are nearer the mirror; before: the same fusion with the views as "
          "reported, neither turned back by their facing angle's predicted "
          "turn nor their learned shifts taken off; plain: the information-"
          "weighted mean of those views without the robust reweighting; "
          "shoulders, hips: RMS of the fused line's horizontal angle "
          "against the truth's; > 10 cm: share of fused joint samples; "
          "summary rows: RMS and mean over runs); then the wand session with "
          "the "
          "person walking: 1 s of background, three floor marks, "
          "{:.0f} s of waving, 15 Hz depth frames (a person who stands "
          "in place stands 1 m along -x meanwhile, at the edge of the "
          "waving, beside the marks). A calibration is "
          "off when any sensor is over 5 mm or 0.3 degrees from its "
          "true pose. Summary rows: the median MAE.",
          seconds, wave_s)});
  return table;
}

}  // namespace trimo
