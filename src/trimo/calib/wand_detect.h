#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "trimo/geometry/camera.h"
#include "trimo/skeleton/body_frame.h"
#include "trimo/util/status.h"

namespace trimo {

// A depth image as a sensor delivers it: row-major millimetres along the
// optical axis, 0 where there is no return.
struct DepthMapView {
  int width = 0;
  int height = 0;
  std::span<const uint16_t> depth_mm;
  uint16_t at(int u, int v) const {
    return depth_mm[static_cast<size_t>(v) * static_cast<size_t>(width) +
                    static_cast<size_t>(u)];
  }
};

// Where one depth image shows the wand's tip, in the sensor's camera
// space (metres), or why it does not.
struct WandDetection {
  bool found = false;
  Eigen::Vector3d tip_in_sensor = Eigen::Vector3d::Zero();
  double quality = 0;  // 0..1
  int pixel_count = 0;
  double pixel_u = 0;
  double pixel_v = 0;
  std::string why_not;  // when not found
};

// ---- The thesis's method (section 3.4.1) ----

struct ThesisWandOptions {
  double c_offset = 0.93;          // eq. 3.5
  double wand_diameter_m = 0.035;  // eq. 3.6
  int max_iterations = 64;

  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// Depth clamping (eq. 3.4, in centimetres: 50..650), iterated binarization
// (eq. 3.5 and 3.6, algorithm 6) that keeps the nearest object's pixels
// within one wand diameter of depth, the bounding box of those pixels and
// its centre, pixel to 3D by the field-of-view model (eq. 3.7: 70 x 60
// degrees over 512 x 424 pixels, centre (256, 212)) and the radius
// correction (eq. 3.8: z plus the box's width).
//
// Where the thesis is silent or cannot be taken literally (documented in
// docs/calibration.md): a pixel with no return (0) is treated as the far
// clamp, not the near one (clamped to 50 cm it would be the nearest
// object); the depth of the centre is the mean depth of the kept pixels;
// eq. 3.7's y is negated to point up as in Kinect's camera space; the box
// width of eq. 3.8 is taken in metres at the wand's depth.
WandDetection DetectWandThesis(const DepthMapView& depth,
                               const ThesisWandOptions& options = {});

// The thesis's frame-to-frame check (end of section 3.4.1): of several
// measurements of one wand position, those farther than `max_deviation_m`
// from their median are dropped; the mean of the rest. Empty input or
// nothing left: not found.
WandDetection CombineThesisMeasurements(
    std::span<const WandDetection> measurements, double max_deviation_m);

// ---- trimo's method ----

struct WandGeometry {
  double tip_radius_m = 0.04;
  double shaft_diameter_m = 0.035;
};

// Finds the wand's sphere among clutter and people: pixels nearer than a
// per-pixel background model (the median of frames without the wand) form
// the foreground; its connected components (neighbours closer than a few
// centimetres in depth) are the candidates; each is back-projected with
// the sensor's pinhole intrinsics and a sphere of the wand tip's known
// radius is fitted (RANSAC on three points, then Gauss-Newton on the
// inliers; a long component gets a sphere at each end). A sphere is the
// tip when enough of its pixels lie on its shell, it shows about as many
// pixels as its size at that depth predicts, the image holds about a
// whole sphere's worth of points around its centre (the shaft's bare end
// holds half), and what it is attached to, in the whole foreground
// around it, lies on one side and is no thicker than the shaft (a hand or
// a foot is as round, but sits on a thicker limb); the quality says how
// well all of these hold.
//
// Without a background every valid pixel is foreground (works while
// nothing else is as round and as near). Not thread-safe; one per sensor.
class WandDetector {
 public:
  struct Options {
    double foreground_margin_m = 0.04;  // nearer than the background by this
    double neighbour_step_m = 0.03;     // depth step that splits components
    int min_pixels = 12;                // smaller components are ignored
    int ransac_iterations = 120;
    double shell_tolerance_m = 0.006;  // inlier distance from the shell
    double min_quality = 0.45;
    // The depth camera's lateral noise (Kinect v2: about 1.6 px): how far
    // its pixels scatter around an outline.
    double lateral_noise_px = 1.6;
    // A sphere closer than this to a bone of a person the sensor's body
    // tracker reports (SetPeople) is part of that person. The wand's tip
    // is a shaft's length (80 cm) from the hand that holds it. Forearms and
    // hands get a margin of their own: a tracker's hands wobble and fail by
    // more than its trunk (docs/simulator.md), and at 15 cm one side view in
    // five found a hand instead of the tip; 20 cm around every bone hid
    // the tip behind a person walking past it.
    double person_margin_m = 0.15;
    double hand_margin_m = 0.20;  // the bones from the elbows out
    // A body tracker turns a person seen from the side toward itself, the
    // shoulders and arms more than the hips and legs (docs/simulator.md,
    // "Side views and hard poses"): the hands it reports from the side
    // are 10-25 cm from the real ones, beyond the margin. Each reported
    // person is turned back by the turn its facing predicts (skeleton/
    // facing.h; the degrees at a side view, the exponent of |sin|) before
    // their bones are kept; 0 takes the bones as reported.
    double facing_turn_shoulders_deg = 24;
    double facing_turn_hips_deg = 14;
    double facing_turn_exponent = 4;
    uint64_t seed = 1;

    // OK, or an error naming the first option out of its range.
    Status Check() const;
  };
  WandDetector(PinholeCamera camera, WandGeometry wand);
  WandDetector(PinholeCamera camera, WandGeometry wand, Options options);

  // Adds a frame without the wand in view to the background model.
  void AddBackground(const DepthMapView& depth);
  int background_frames() const { return background_frames_; }
  // The floor in the background, in camera space: unit normal n (up) and
  // offset d with n.p + d = 0 on it; found when the background shows a
  // plane below the camera that faces up within 45 degrees of the camera's
  // up, and holds the most background pixels of those. A tip found within
  // two and a half centimetres of resting on it is resting on it (a floor
  // mark): its height is then taken from the floor, which is known far
  // better than from the tip's lower side, hidden in the floor's depth.
  const std::optional<Eigen::Vector4d>& floor() const;

  // The people the same sensor's body tracker reports at (about) the
  // time of the next depth frames, in its camera space: a person's hand,
  // foot or head is as round as the wand's tip, and where the tracker
  // puts that person's bones (turned back by their facing: Options) no tip
  // is searched for. Up is the floor's normal when the background shows
  // the floor, else the camera's +y. Kept until the next call; empty:
  // nobody.
  void SetPeople(std::span<const Body> bodies);

  WandDetection Detect(const DepthMapView& depth);

 private:
  void UpdateBackground();
  void FitFloor() const;

  PinholeCamera camera_;
  WandGeometry wand_;
  Options options_;
  uint64_t rng_state_;
  std::vector<std::vector<uint16_t>> background_samples_;  // per frame
  std::vector<uint16_t> background_mm_;                    // per pixel
  int background_frames_ = 0;
  // The reported people's bones (both ends tracked or inferred).
  struct PersonBone {
    Eigen::Vector3d a, b;
    double margin_m;
  };
  std::vector<PersonBone> person_bones_;
  mutable std::optional<Eigen::Vector4d> floor_;
  mutable bool floor_stale_ = true;
  // Scratch, kept between frames.
  std::vector<int32_t> label_;
  std::vector<int32_t> stack_;
  std::vector<std::vector<int32_t>> components_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector3d> fit_points_;
  std::vector<Eigen::Vector3d> band_points_;
};

}  // namespace trimo
