// Self-calibration on rendered depth images with known poses: the thesis's
// wand localization (its figure 4.3) and trimo's, then every sensor's pose
// from the moving wand, the thesis's two-position method and people.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "trimo/calib/calibration.h"
#include "trimo/calib/world_frame_error.h"
#include "trimo/eval/evals.h"
#include "trimo/eval/parallel.h"
#include "trimo/eval/simulated_session.h"
#include "trimo/fusion/body_fusion.h"
#include "trimo/sim/scenario.h"
#include "trimo/sim/sensor_sim.h"
#include "trimo/sim/simulated_wand.h"
#include "trimo/util/data_dir.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kRate = 15;  // depth frames per second searched for the wand

// Figure 4.3: one sensor, the wand at a distance and an angle off axis.
void WandLocalizationRows(const EvalOptions& options, EvalTable& table) {
  RoomSpec open;
  open.walls = false;
  open.floor = false;
  VirtualSensor sensor;
  sensor.world_from_sensor = LookAt({0, 1, 0}, {0, 1, 5});
  struct Cell {
    double distance, angle;
    double err[2] = {0, 0};
    int found[2] = {0, 0};
    int frames = 0;
  };
  std::vector<Cell> cells;
  for (double d : {0.8, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0})
    for (double a : {0.0, 10.0, 20.0, 30.0}) cells.push_back({d, a});
  const int frames = 10;
  ParallelFor(cells.size(), [&](size_t i) {
    Cell& c = cells[i];
    const Eigen::Vector3d target(c.distance * std::sin(c.angle * kDeg), 1.0,
                                 c.distance * std::cos(c.angle * kDeg));
    // The thesis's wand: a plain upright stick, 3.5 cm thick; its position
    // is the centre of its axis.
    Scene thesis_scene;
    WandSpec stick;
    stick.tip_radius_m = 0;
    stick.shaft_length_m = 0.3;
    stick.tip_centre = target + Eigen::Vector3d(0, 0.15, 0);
    stick.rests.push_back(
        {stick.tip_centre, 0, 1e9, -Eigen::Vector3d::UnitY()});
    thesis_scene.SetWand(stick);
    // trimo's: the sphere tip on a shaft pointing down; its centre.
    Scene trimo_scene;
    WandSpec wand;
    wand.tip_centre = target;
    wand.enter_s = 0.5;  // background frames first
    trimo_scene.SetWand(wand);
    const auto thesis = SimulateWandDetections(
        thesis_scene, sensor, open, DepthNoiseParams(), {0, 0.035}, 1.0,
        1.0 + frames / kRate, kRate, options.seed + i, true);
    const auto ours = SimulateWandDetections(
        trimo_scene, sensor, open, DepthNoiseParams(), WandGeometry(), 0,
        0.5 + frames / kRate, kRate, options.seed + i, false);
    const Rigid3 sensor_from_world = sensor.world_from_sensor.Inverse();
    const Eigen::Vector3d truth = sensor_from_world * target;
    for (int m = 0; m < 2; ++m) {
      for (const TimedWandDetection& d : m == 0 ? thesis : ours) {
        if (!d.detection.found) continue;
        ++c.found[m];
        c.err[m] += (d.detection.tip_in_sensor - truth).norm();
      }
    }
    c.frames = frames;
  });
  double range_err[2] = {0, 0};
  int range_n[2] = {0, 0};
  for (const Cell& c : cells) {
    for (int m = 0; m < 2; ++m) {
      nlohmann::json row = {
          {"part", "wand position"},
          {"method", m == 0 ? "thesis" : "trimo"},
          {"distance_m", c.distance},
          {"angle_deg", c.angle},
          {"found", static_cast<double>(c.found[m]) / c.frames}};
      if (c.found[m]) {
        const double mae = c.err[m] / c.found[m];
        row["position_error_m"] = mae;
        if (c.distance >= 0.8 && c.distance <= 3.5) {
          range_err[m] += c.err[m];
          range_n[m] += c.found[m];
        }
      }
      table.rows.push_back(row);
    }
  }
  for (int m = 0; m < 2; ++m) {
    nlohmann::json row = {{"part", "wand position"},
                          {"method", m == 0 ? "thesis" : "trimo"},
                          {"sensor", "0.8-3.5 m"}};
    if (range_n[m]) row["position_error_m"] = range_err[m] / range_n[m];
    table.rows.push_back(row);
  }
}

struct PoseResult {
  double position_error = 0;
  double rotation_error_deg = 0;
};

// Pose error of a calibration, in the true world frame or (when the method
// fixes its own frame) after placing its reference sensor where it truly
// is.
std::map<uint32_t, PoseResult> PoseErrors(const Rig& rig, const Calibration& c,
                                          bool align_by_first) {
  Rigid3 true_from_est;
  if (align_by_first) {
    const VirtualSensor& first = rig.sensors.front();
    true_from_est =
        first.world_from_sensor * c.Find(first.id)->world_from_sensor.Inverse();
  }
  std::map<uint32_t, PoseResult> out;
  for (const VirtualSensor& s : rig.sensors) {
    const Rigid3 est = true_from_est * c.Find(s.id)->world_from_sensor;
    out[s.id] = {(est.translation - s.position()).norm(),
                 RotationAngleBetween(est, s.world_from_sensor) / kDeg};
  }
  return out;
}

Status PoseRows(const EvalOptions& options, const std::string& rig_name,
                EvalTable& table) {
  TRIMO_ASSIGN_OR_RETURN(const Rig rig, LoadRig(rig_name));
  std::map<uint32_t, PinholeCamera> cameras;
  for (const VirtualSensor& s : rig.sensors) cameras[s.id] = s.camera;
  const double wave_s = options.seconds > 0 ? options.seconds : 20;
  const RoomSpec room = RoomSpec::WithClutter();
  const DepthNoiseParams noise;
  const WandGeometry geometry;

  // The moving wand: 1 s without it (the background), the three floor
  // marks, then waved.
  Scene wand_scene;
  WandSpec wand;
  wand.waved = true;
  wand.tip_centre = {0, 1.1, 0};
  wand.enter_s = 1.0;
  wand.AddFloorMarks(1.5);
  const double wand_end = 7.0 + wave_s;
  wand.leave_s = wand_end;
  wand_scene.SetWand(wand);
  // The thesis's two positions, held at 1 m (every sensor sees them).
  Scene two_scene;
  WandSpec two;
  two.tip_centre = {0, 1.0, 0};
  two.enter_s = 1.0;
  two.AddMarks(1.5, 1.5, {{0, 1.0, 0}, {1, 1.0, 0}});
  two.leave_s = 5.0;
  two_scene.SetWand(two);

  std::vector<std::vector<PointSample>> wand_samples(rig.sensors.size());
  std::vector<std::vector<PointSample>> two_samples(rig.sensors.size());
  ParallelFor(rig.sensors.size(), [&](size_t k) {
    const VirtualSensor& s = rig.sensors[k];
    for (const auto& d :
         SimulateWandDetections(wand_scene, s, room, noise, geometry, 0,
                                wand_end, kRate, options.seed, false)) {
      if (d.detection.found)
        wand_samples[k].push_back({s.id, d.t_true_s, 0,
                                   d.detection.tip_in_sensor,
                                   d.detection.quality});
    }
    for (const auto& d :
         SimulateWandDetections(two_scene, s, room, noise, geometry, 0, 5.0,
                                kRate, options.seed, false)) {
      if (d.detection.found)
        two_samples[k].push_back({s.id, d.t_true_s, 0,
                                  d.detection.tip_in_sensor,
                                  d.detection.quality});
    }
  });
  auto flatten = [](const std::vector<std::vector<PointSample>>& v) {
    std::vector<PointSample> all;
    for (const auto& s : v) all.insert(all.end(), s.begin(), s.end());
    return all;
  };

  // People: a walk around a circle, seen by the body trackers.
  Scenario walk;
  walk.rig = rig_name;
  walk.seed = options.seed;
  walk.people = {PersonScenario{"walk_arm_swing"}};
  // The trackers' error model from a scenario file, if one was given.
  if (!options.scenario.empty()) {
    TRIMO_ASSIGN_OR_RETURN(const Scenario given,
                           ReadScenario(options.scenario));
    walk.params = given.params;
  }
  const double walk_s = 20;
  walk.seconds = walk_s;
  TRIMO_ASSIGN_OR_RETURN(const SimulatedSession walk_session,
                         SimulateSession(walk));
  std::vector<PointSample> skeleton_samples;
  for (size_t k = 0; k < rig.sensors.size(); ++k) {
    for (const SimulatedBodyFrame& f : walk_session.frames[k]) {
      if (f.frame.bodies.size() != 1) continue;
      AppendSkeletonLandmarks(rig.sensors[k].id, NanosToSeconds(f.t_true_ns),
                              f.frame.bodies[0], &skeleton_samples);
    }
  }

  std::map<uint32_t, Rigid3> true_poses;
  for (const VirtualSensor& s : rig.sensors)
    true_poses[s.id] = s.world_from_sensor;
  const double true_mae = FusedMaeWithPoses(walk_session, true_poses, walk_s);
  table.rows.push_back({{"part", "sensor pose"},
                        {"method", "true poses"},
                        {"rig", rig_name},
                        {"sensor", "all"},
                        {"fused_mae_m", true_mae}});

  struct Method {
    const char* name;
    StatusOr<Calibration> calibration;
    bool align;
  };
  std::vector<Method> methods;
  methods.push_back(
      {"wand", CalibrateWithWand(flatten(wand_samples), cameras), false});
  CalibrationOptions two_options;
  two_options.first_mark_in_world = {0, 1.0, 0};
  methods.push_back(
      {"two-position",
       CalibrateTwoPosition(flatten(two_samples), cameras, two_options),
       false});
  methods.push_back(
      {"skeleton", CalibrateFromSkeletons(skeleton_samples, cameras), true});
  for (Method& m : methods) {
    if (!m.calibration.ok()) {
      table.rows.push_back({{"part", "sensor pose"},
                            {"method", m.name},
                            {"rig", rig_name},
                            {"sensor", "failed"}});
      table.notes.push_back(fmt::format("{} on {}: {}", m.name, rig_name,
                                        m.calibration.status().message()));
      continue;
    }
    const Calibration& c = *m.calibration;
    const auto errors = PoseErrors(rig, c, m.align);
    double pos_sum = 0, rot_max = 0;
    for (const VirtualSensor& s : rig.sensors) {
      const PoseResult& e = errors.at(s.id);
      const SensorCalibration* sc = c.Find(s.id);
      pos_sum += e.position_error;
      rot_max = std::max(rot_max, e.rotation_error_deg);
      table.rows.push_back({{"part", "sensor pose"},
                            {"method", m.name},
                            {"rig", rig_name},
                            {"sensor", std::to_string(s.id)},
                            {"position_error_m", e.position_error},
                            {"rotation_error_deg", e.rotation_error_deg},
                            {"residual_rms_m", sc->residual_rms_m},
                            {"observations", sc->observations}});
    }
    std::map<uint32_t, Rigid3> poses;
    Rigid3 true_from_est;
    if (m.align) {
      const VirtualSensor& first = rig.sensors.front();
      true_from_est = first.world_from_sensor *
                      c.Find(first.id)->world_from_sensor.Inverse();
    }
    for (const VirtualSensor& s : rig.sensors)
      poses[s.id] = true_from_est * c.Find(s.id)->world_from_sensor;
    // How much of the error is the world frame (origin, up, heading) and
    // how much the sensors' poses relative to each other: the positions'
    // error after the best rigid fit onto the truth.
    std::vector<Eigen::Vector3d> truth, estimate;
    for (const VirtualSensor& s : rig.sensors) {
      truth.push_back(s.position());
      estimate.push_back(c.Find(s.id)->world_from_sensor.translation);
    }
    const Rigid3 fit = FitRigid(truth, estimate);
    // The world frame against the true one: its tilt for every method, its
    // origin where the method fixes it where the truth does (the floor
    // marks, the still positions; a person's is under their mean pelvis).
    const WorldFrameError frame = MeasureWorldFrame(c, true_poses);
    double relative_sum = 0;
    for (size_t k = 0; k < truth.size(); ++k)
      relative_sum += (fit * estimate[k] - truth[k]).norm();
    table.rows.push_back(
        {{"part", "sensor pose"},
         {"method", m.name},
         {"rig", rig_name},
         {"sensor", "all"},
         {"position_error_m",
          pos_sum / static_cast<double>(rig.sensors.size())},
         {"rotation_error_deg", rot_max},
         {"relative_position_error_m",
          relative_sum / static_cast<double>(truth.size())},
         {"frame_tilt_deg", frame.tilt_deg},
         {"residual_rms_m", c.residual_rms_m},
         {"fused_mae_m", FusedMaeWithPoses(walk_session, poses, walk_s)}});
    if (!m.align) table.rows.back()["frame_origin_m"] = frame.origin_m;
  }
  return Status::Ok();
}

// Calibration from people over walks: the sweep's walking motions (the
// CMU walks and the circular walk), --sets seeds each (default 3), 20 s
// each. The method fixes its own world frame, so each calibration is
// first put onto the truth by the rigid transform that best fits the
// sensors' origins and axes; then every sensor's error against the
// targets (2 degrees and 8 cm), its uncertainty from the data, and the
// walk fused with these poses against the same with the true ones.
Status PeopleWalkRows(const EvalOptions& options, const std::string& rig_name,
                      EvalTable& table) {
  const std::vector<std::string> motions = {
      (DataDir() / "mocap/cmu/35_01.amc").string(),
      (DataDir() / "mocap/cmu/131_01.bvh").string(), "walk_arm_swing"};
  const int seeds = options.sets > 0 ? options.sets : 3;
  const double walk_s = 20;
  struct Result {
    Status status = Status::Ok();
    std::string motion;
    uint64_t seed = 0;
    double worst_position_m = 0, worst_rotation_deg = 0;
    int sensors = 0, within = 0;
    double worst_uncertainty_m = 0, worst_uncertainty_deg = 0;
    double mae_m = 0, true_mae_m = 0;
  };
  std::vector<Result> results(motions.size() * static_cast<size_t>(seeds));
  ParallelFor(results.size(), [&](size_t job) {
    Result& r = results[job];
    Scenario walk;
    walk.rig = rig_name;
    walk.seed = options.seed + job % static_cast<size_t>(seeds);
    walk.people = {PersonScenario{motions[job / static_cast<size_t>(seeds)]}};
    walk.seconds = walk_s;
    r.motion = std::filesystem::path(walk.people[0].motion).filename().string();
    r.seed = walk.seed;
    auto session = SimulateSession(walk);
    if (!session.ok()) {
      r.status = session.status();
      return;
    }
    auto people = CalibrateSessionFromPeople(*session);
    if (!people.ok()) {
      r.status = people.status();
      return;
    }
    const Calibration* c = &people->calibration;
    const std::map<uint32_t, Rigid3>& true_poses = people->true_poses;
    const Rigid3 true_from_estimate =
        MeasureWorldFrame(*c, true_poses).truth_from_calibrated;
    std::map<uint32_t, Rigid3> poses;
    for (const VirtualSensor& v : session->rig.sensors) {
      const SensorCalibration* sc = c->Find(v.id);
      poses[v.id] = true_from_estimate * sc->world_from_sensor;
      const double position = (poses[v.id].translation - v.position()).norm();
      const double rotation =
          RotationAngleBetween(poses[v.id], v.world_from_sensor) / kDeg;
      r.worst_position_m = std::max(r.worst_position_m, position);
      r.worst_rotation_deg = std::max(r.worst_rotation_deg, rotation);
      ++r.sensors;
      r.within += position <= 0.08 && rotation <= 2;
      r.worst_uncertainty_m = std::max(r.worst_uncertainty_m,
                                       sc->position_uncertainty_m.value_or(0));
      r.worst_uncertainty_deg = std::max(
          r.worst_uncertainty_deg, sc->rotation_uncertainty_deg.value_or(0));
    }
    r.mae_m = FusedMaeWithPoses(*session, poses, walk_s);
    r.true_mae_m = FusedMaeWithPoses(*session, true_poses, walk_s);
  });
  int sensors = 0, within = 0, failed = 0;
  double worst_position = 0, worst_rotation = 0, worst_ratio = 0;
  for (const Result& r : results) {
    if (!r.status.ok()) {
      ++failed;
      table.rows.push_back({{"part", "people, walks"},
                            {"method", r.motion},
                            {"rig", rig_name},
                            {"sensor", "failed"}});
      table.notes.push_back(fmt::format("people on {} {} seed {}: {}", rig_name,
                                        r.motion, r.seed, r.status.message()));
      continue;
    }
    sensors += r.sensors;
    within += r.within;
    worst_position = std::max(worst_position, r.worst_position_m);
    worst_rotation = std::max(worst_rotation, r.worst_rotation_deg);
    worst_ratio = std::max(worst_ratio, r.mae_m / r.true_mae_m);
    table.rows.push_back(
        {{"part", "people, walks"},
         {"method", fmt::format("{} seed {}", r.motion, r.seed)},
         {"rig", rig_name},
         {"sensor", "worst"},
         {"position_error_m", r.worst_position_m},
         {"rotation_error_deg", r.worst_rotation_deg},
         {"within_share", static_cast<double>(r.within) / r.sensors},
         {"position_uncertainty_m", r.worst_uncertainty_m},
         {"rotation_uncertainty_deg", r.worst_uncertainty_deg},
         {"fused_mae_m", r.mae_m},
         {"true_mae_m", r.true_mae_m}});
  }
  if (sensors > 0) {
    table.rows.push_back(
        {{"part", "people, walks"},
         {"method", fmt::format("all, {} failed", failed)},
         {"rig", rig_name},
         {"sensor", "worst"},
         {"position_error_m", worst_position},
         {"rotation_error_deg", worst_rotation},
         {"within_share", static_cast<double>(within) / sensors},
         {"mae_ratio", worst_ratio}});
  }
  return Status::Ok();
}

}  // namespace

StatusOr<EvalTable> EvalCalibration(const EvalOptions& options) {
  EvalTable table;
  table.name = "calibration";
  table.title =
      "Self-calibration on rendered depth images: wand position against "
      "distance and angle off axis (thesis figure 4.3), and sensor poses "
      "from the moving wand, the two-position method and people";
  table.columns = {{"part", "part"},
                   {"method", "method"},
                   {"rig", "rig"},
                   {"sensor", "sensor"},
                   {"distance_m", "dist m", 1, 1},
                   {"angle_deg", "angle deg", 1, 0},
                   {"found", "found %", 100, 0},
                   {"position_error_m", "pos err mm", 1000, 1},
                   {"rotation_error_deg", "rot err deg", 1, 2},
                   {"relative_position_error_m", "rel err mm", 1000, 1},
                   {"residual_rms_m", "residual mm", 1000, 1},
                   {"frame_tilt_deg", "frame tilt deg", 1, 2},
                   {"frame_origin_m", "frame origin mm", 1000, 1},
                   {"within_share", "in 2 deg 8 cm %", 100, 0},
                   {"position_uncertainty_m", "+- mm", 1000, 1},
                   {"rotation_uncertainty_deg", "+- deg", 1, 2},
                   {"fused_mae_m", "fused MAE cm", 100, 2},
                   {"true_mae_m", "true poses cm", 100, 2},
                   {"mae_ratio", "MAE ratio", 1, 2}};
  auto progress = [&](double f) {
    if (options.progress) options.progress(f);
  };
  WandLocalizationRows(options, table);
  std::vector<std::string> rigs = {"thesis4", "ring8"};
  if (!options.rig.empty()) rigs = {options.rig};
  progress(0.2);
  for (size_t i = 0; i < rigs.size(); ++i) {
    TRIMO_RETURN_IF_ERROR(PoseRows(options, rigs[i], table));
    TRIMO_RETURN_IF_ERROR(PeopleWalkRows(options, rigs[i], table));
    progress(0.2 + 0.8 * static_cast<double>(i + 1) /
                       static_cast<double>(rigs.size()));
  }
  table.notes.insert(
      table.notes.begin(),
      {"Wand position: the thesis's method finds its own wand (a plain "
       "3.5 cm stick, upright, the nearest thing in an open space) by "
       "algorithm 6 and the field-of-view model (eq. 3.7-3.8); trimo's "
       "finds a 4 cm sphere tip by background model, components and a "
       "sphere fit with the pinhole intrinsics. 10 frames per cell, Kinect v2 "
       "depth noise.",
       "Sensor pose: 15 Hz depth frames in a room with clutter; wand: 1 s "
       "of background, three floor marks, then waved (default 20 s); "
       "two-position: held still at two places 1 m apart; skeleton: a 20 s "
       "walk around a 1 m circle, its pose error measured after placing the "
       "first sensor where it truly is (the method fixes its own world frame). "
       "Rotation error in the summary row is the worst sensor's; fused MAE: "
       "that walk fused by trimo with the poses found.",
       "People, walks: the CMU walks and the circular walk, --sets seeds "
       "each (default 3), 20 s; each calibration put onto the truth by the "
       "rigid transform that best fits the sensors' origins and axes, then "
       "the worst sensor's error, the share of sensors within 2 degrees and "
       "8 cm, the worst uncertainty from the data (jackknife, relative to "
       "the reference sensor), the walk fused with these poses and with the "
       "true ones; summary: the worst MAE ratio."});
  return table;
}

}  // namespace trimo
