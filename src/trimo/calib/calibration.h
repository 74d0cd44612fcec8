#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// One point one sensor saw at one server time: the wand's tip, or a body
// landmark (track = which landmark; all wand samples share track 0).
struct PointSample {
  uint32_t sensor_id = 0;
  double t_s = 0;  // capture time, in server time
  int track = 0;
  Eigen::Vector3d in_sensor = Eigen::Vector3d::Zero();
  double weight = 1;
};

struct SensorCalibration {
  uint32_t sensor_id = 0;
  Rigid3 world_from_sensor;
  PinholeCamera intrinsics;
  // RMS distance of its points from the common positions, leaving out
  // the outliers (farther than 5 cm: a wrong detection).
  double residual_rms_m = 0;
  int observations = 0;  // samples it gave
  int matched = 0;       // of those, seen by another sensor too
  int outliers = 0;      // of the matched
  // How far the pose moves when a fifth of the session is left out
  // (jackknife over five blocks of time, one sigma), relative to the
  // reference sensor: what the data itself says of its precision. Only
  // the calibration from people estimates it. Not in it: a tracker's
  // skeleton sits a few cm from the person's joints, differently in each
  // view (Wang et al. 2015), and a session with one person shows no sign
  // of that shift, which moves the sensor with it (docs/calibration.md).
  std::optional<double> position_uncertainty_m;
  std::optional<double> rotation_uncertainty_deg;
};

enum class CalibrationMethod {
  kWand,         // trimo's moving wand (CalibrateWithWand)
  kTwoPosition,  // the thesis's two still positions (CalibrateTwoPosition)
  kSkeleton,     // from people (CalibrateFromSkeletons)
};
// "wand", "two-position", "skeleton": as the command line and the
// calibration file name them.
std::string_view CalibrationMethodName(CalibrationMethod method);
std::optional<CalibrationMethod> CalibrationMethodNamed(std::string_view name);

// How the world axes were fixed.
enum class WorldFrame {
  kFloorMarks,       // the wand tip set on the floor at the origin, +x, +z
  kStillPositions,   // the first two still wand positions (two-position)
  kPerson,           // up along a person's spine, floor at their feet
  kFloorPlane,       // the floor plane in the sensors' depth images
  kReferenceSensor,  // one sensor's camera space: nothing else was found
};
// "floor-marks", "still-positions", "person", "floor-plane",
// "reference-sensor".
std::string_view WorldFrameName(WorldFrame frame);
std::optional<WorldFrame> WorldFrameNamed(std::string_view name);

struct Calibration {
  CalibrationMethod method = CalibrationMethod::kWand;
  WorldFrame world_frame = WorldFrame::kReferenceSensor;
  // For people: which marks were found when, which sensor is the
  // reference, what to do for a better frame.
  std::string world_frame_description;
  // How the solver ended (iterations, cost before and after, converged or
  // not): printed by `trimo calibrate` and the server's log.
  std::string solver_report;
  int64_t created_unix_ns = 0;
  double duration_s = 0;  // of the observations used
  std::vector<SensorCalibration> sensors;
  double residual_rms_m = 0;  // all sensors

  const SensorCalibration* Find(uint32_t sensor_id) const;
};

struct CalibrationOptions {
  // Every sensor's samples are interpolated to a common grid of server
  // times; neighbours further apart than this are not interpolated.
  double grid_rate_hz = 30;
  double max_gap_s = 0.15;
  // Neighbours that agree within rest_radius_m (the wand held still) are
  // interpolated across up to this long: a still tip is where it was, and
  // a sensor that renders slowly (a loaded client) still shows each floor
  // mark's rest, 0.5 s long, as one.
  double max_still_gap_s = 1.0;
  // Sensors whose wand positions come further apart (depth frames sent a
  // few a second, at the same instants for every sensor): interpolated
  // across up to this long instead of max_gap_s.
  std::map<uint32_t, double> sensor_max_gap_s;
  // A sensor's wand samples that jump away from the tip and back within
  // max_jump_window_s, farther than the tip moves at max_tip_speed_mps
  // (plus 5 cm), are left out: something else taken for the tip for a
  // frame or a few (a hand, the head of a person walking by) must not
  // split a floor mark's rest.
  double max_tip_speed_mps = 4;
  double max_jump_window_s = 0.4;
  int min_samples = 30;  // per sensor, shared with the others
  double huber_m = 0.01;
  double tip_radius_m = 0.04;
  // Floor marks: the wand still for this long within this radius.
  double rest_min_s = 0.5;
  double rest_radius_m = 0.015;
  // Two-position method: where the first still position is in the world
  // (the thesis's origin is the wand itself).
  Eigen::Vector3d first_mark_in_world = Eigen::Vector3d(0, 0.04, 0);
  // How precisely the wand's tip is found, by distance: sigma(z) =
  // wand_sigma_at_1m_m * z^wand_sigma_exponent (z in metres along the
  // sensor's axis). Each wand sample counts with 1 / sigma(z)^2 (times its
  // detection quality), so that a position seen at 1 m is not outvoted by
  // the same position seen at 4 m, 25 times less precise. The defaults fit
  // the detector's error on Kinect v2 depth noise, 0.3 mm at 0.8 m to 12 mm
  // at 4 m (docs/accuracy.md, "Wand position against distance"); 0 for the
  // exponent weighs every distance alike.
  double wand_sigma_at_1m_m = 0.0005;
  double wand_sigma_exponent = 2.3;
  // For tests: no Ceres refinement (the closed form only).
  bool refine = true;
  // Calibration from people: the pelvis must travel across the floor at
  // least this far (RMS of its path about its mean along the path's
  // longest horizontal axis, as the sensor that saw most of it saw it):
  // the landmarks of a person standing or turning in place lie on one
  // vertical line, which leaves each sensor's turn about it free.
  double min_walk_spread_m = 0.2;

  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// How much of a sensor's view the wand has been through, 0..1: the share
// of its 27 regions (3 x 3 parts of the image, each at 0.5-1.5 m, 1.5-2.5
// m and beyond 2.5 m) holding at least one of `tips` (camera space). A
// calibration is well conditioned when the wand went everywhere the
// sensors look, not only through the middle; shown live while waving.
double ViewCoverage(const PinholeCamera& camera,
                    std::span<const Eigen::Vector3d> tips);

// trimo's moving-wand calibration (docs/calibration.md): the samples of
// all sensors are matched by server time (interpolated to one grid); each
// sensor's pose is found in closed form (Umeyama) against the sensors
// already placed, starting from the one with most samples; then every
// pose and every wand position are refined together with Ceres under a
// Huber loss. The world frame comes from the floor marks (the wand tip set
// on the floor at the origin, on +x and on +z, in that order); without
// them it is the first sensor's. `sensors` lists every sensor expected,
// with its intrinsics: one that never saw the wand, saw too little, or
// shares too little with the others is an error naming it.
// OK when the calibration's world frame is the floor marks', else the
// error that says what was found and how to mark the floor (for
// --require-floor-marks: a session that must not go on in a frame the
// user did not choose).
Status RequireFloorMarks(const Calibration& c);

StatusOr<Calibration> CalibrateWithWand(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options = {});

// Whether the wand samples so far place every sensor: CalibrateWithWand's
// placement in closed form, without the refinement or the world frame
// (cheap enough to ask every few seconds while the wand is waved). Ok, or
// the error CalibrateWithWand would give for too little or disagreeing
// data (FailedPrecondition: waving longer may help).
Status CheckWandPlacement(std::span<const PointSample> samples,
                          const std::map<uint32_t, PinholeCamera>& sensors,
                          const CalibrationOptions& options = {});

// Whether the wand samples so far place every sensor and hold the floor
// marks: CheckWandPlacement's closed-form placement (its error, if it
// fails), then the rests of the wand's path as CalibrateWithWand looks for
// them. Ok, or NotFound saying what was found of the marks and what the
// user should do (waving on and asking for the marks again may help).
Status CheckFloorMarks(std::span<const PointSample> samples,
                       const std::map<uint32_t, PinholeCamera>& sensors,
                       const CalibrationOptions& options = {});

// The wand's path as the floor marks are looked for in it: every sensor
// placed in closed form (CheckWandPlacement's solve), at each instant of
// the common time grid the mean of the sensors' views that agree with
// their median (within 5 cm), in the reference sensor's camera space.
// For diagnosing a session whose marks were missed (`trimo eval
// floor-marks`).
struct WandPath {
  uint32_t reference_sensor = 0;
  std::vector<std::pair<double, Eigen::Vector3d>> points;  // time-sorted
};
StatusOr<WandPath> FusedWandPath(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options = {});

// The thesis's two-position method (section 3.4.2): every sensor upright
// (its y axis the world's up); the first two floor marks (the wand held
// still at two places) define the world origin and the axis through them
// (our +x, the thesis's y); each sensor's rotation about the vertical is
// the angle between its own view of that displacement and the axis (eq.
// 3.9, with the sign the displacement's other component gives), its
// translation puts the first mark at the origin.
StatusOr<Calibration> CalibrateTwoPosition(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options = {});

// The landmarks of the skeleton method: joints on the body's midline keep
// their joint index as track; a left/right pair's midpoint is track 100 +
// the left joint's index.
inline constexpr int kSkeletonTrackSpineBase = 0;
inline constexpr int kSkeletonTrackSpineShoulder = 20;
inline constexpr int kSkeletonTrackMidAnkles = 114;
inline constexpr int kSkeletonTrackMidFeet = 115;
// Appends the landmarks of one body (Tracked joints only; a pair needs
// both sides Tracked).
void AppendSkeletonLandmarks(uint32_t sensor_id, double t_s, const Body& body,
                             std::vector<PointSample>* out);

// From people, without a wand: body landmarks that do not change with a
// left/right swap (the spine joints, the head, and the midpoints of each
// left/right pair), seen by several sensors at the same time, are matched
// like wand positions. The world frame: up from the person's spine (feet
// to shoulders), the floor at the lowest foot, the origin under the mean
// pelvis, +z along the first sensor's view. A person who did not walk
// (min_walk_spread_m) is refused with what to do instead. Each sensor's
// uncertainty comes from the jackknife (SensorCalibration).
StatusOr<Calibration> CalibrateFromSkeletons(
    std::span<const PointSample> samples,
    const std::map<uint32_t, PinholeCamera>& sensors,
    const CalibrationOptions& options = {});

// A calibration whose world frame is one sensor's camera space (the wand's
// floor marks were not found), levelled by the people its sensors saw
// meanwhile: `landmarks` are body landmarks (AppendSkeletonLandmarks) in
// each sensor's space, at server time. Up is the mean direction from the
// mid-ankles to the spine at the shoulders; the floor lies at the feet (a
// low percentile of the mid-feet's heights, which a glitching foot does
// not pull down); the origin on the floor under the mean pelvis; +z along
// the reference sensor's view, made level. The sensors' poses relative to
// each other are kept. FailedPrecondition naming what is missing when no
// sensor saw a person upright for long enough (the calibration is then
// left as it is).
Status LevelWithPeople(std::span<const PointSample> landmarks,
                       Calibration* calibration);

// Puts a calibration's world on a new up and origin (both in its current
// world): +y along `up`, the origin at `origin`, +z along the reference
// (first) sensor's view made level, +x = y x z. The sensors' poses
// relative to each other are kept. FailedPrecondition when the reference
// sensor looks straight along `up` (no level direction to take +z from);
// the calibration is then left as it is.
Status RebaseWorld(const Eigen::Vector3d& up, const Eigen::Vector3d& origin,
                   Calibration* calibration);

// Still periods of one trajectory (sorted by time): their mean positions,
// in order.
struct Rest {
  Eigen::Vector3d position;
  double start_s;
  double end_s;
};
std::vector<Rest> FindRests(
    std::span<const std::pair<double, Eigen::Vector3d>> trajectory,
    double min_s, double radius_m);

// The world frame of three floor marks (tip centres, `tip_radius_m` above
// the floor): origin under the first, +x toward the second, +y up.
// Of the rests of a wand trajectory (in the reference frame), the three
// that are the floor marks, and the world frame they give; nothing when no
// three fit.
struct FloorMarks {
  Rigid3 world_from_ref;
  size_t origin, x, z;  // indices into the rests
};
std::optional<FloorMarks> FindFloorMarks(
    std::span<const Rest> rests,
    std::span<const std::pair<double, Eigen::Vector3d>> trajectory,
    double tip_radius_m);

StatusOr<Rigid3> WorldFromFloorMarks(const Eigen::Vector3d& origin_mark,
                                     const Eigen::Vector3d& x_mark,
                                     const Eigen::Vector3d& z_mark,
                                     double tip_radius_m);

}  // namespace trimo
