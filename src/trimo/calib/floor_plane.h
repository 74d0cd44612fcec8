#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <span>

#include "trimo/calib/calibration.h"
#include "trimo/calib/wand_detect.h"
#include "trimo/geometry/camera.h"
#include "trimo/util/status.h"

namespace trimo {

// The floor as one depth image shows it, in the sensor's camera space: the
// points p with normal . p + offset_m = 0, the unit normal pointing up (to
// the side the sensor is on, so offset_m is the sensor's height).
struct FloorPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  double offset_m = 0;
  int inliers = 0;   // pixels of the image on it (of those sampled)
  double rms_m = 0;  // their RMS distance from it
};

struct FloorPlaneOptions {
  int pixel_stride = 4;    // every 4th pixel of every 4th row is sampled
  int iterations = 300;    // RANSAC's three-point candidates
  double inlier_m = 0.03;  // at 4 m a Kinect v2's depth noise is ~1 cm
  // The floor's normal lies within this of the sensor's +y: a sensor is
  // mounted upright, give or take a tilt, so walls (their normals level)
  // and the ceiling (below it, nothing) are not taken for the floor.
  double max_tilt_deg = 45;
  double min_height_m = 0.2;  // the floor lies at least this far below
  // At least this share of the sampled pixels with a return lie on it.
  double min_share = 0.05;
  uint64_t seed = 1;  // RANSAC's draws: the same image, the same plane

  // OK, or an error naming the first option out of its range.
  Status Check() const;
};

// The floor plane of one depth image: RANSAC over back-projected pixels
// for the largest plane that is below the sensor and roughly level in its
// view (people, walls and boxes are other planes or none), then a least-
// squares fit to that plane's inliers. FailedPrecondition saying why when
// too little of the image is floor (the sensor looks at a wall, the floor
// is out of its view).
StatusOr<FloorPlane> FitFloorPlane(const DepthMapView& depth,
                                   const PinholeCamera& camera,
                                   const FloorPlaneOptions& options = {});

// A calibration whose world frame is one sensor's camera space (the wand's
// floor marks were not found), levelled by the floor its sensors' depth
// images show: `planes` per sensor, each in its camera space. Up is the
// mean of the planes' normals in the calibration's frame (each weighed by
// its inliers; a plane more than 3 degrees off their median normal, or
// more than 5 cm off their median height, is left out: a box top, a
// table), the floor at their mean height, the origin on the floor where
// the sensors' views cross (RigCentreOnFloor), +z along the reference
// sensor's view made level. FailedPrecondition when no placed sensor has a
// plane (the calibration is then left as it is).
Status LevelWithFloorPlanes(const std::map<uint32_t, FloorPlane>& planes,
                            Calibration* calibration);

// A calibration in a camera's frame (the floor marks not found) made level
// by the best of what else the sensors saw: the floor in their depth
// images (LevelWithFloorPlanes), else the people in view
// (LevelWithPeople). When neither can, it stays in the camera's frame and
// its description says why each could not.
void LevelWithoutFloorMarks(const std::map<uint32_t, FloorPlane>& planes,
                            std::span<const PointSample> people_landmarks,
                            Calibration* calibration);

// Where a rig's sensors look, on the floor (`up`, the floor at height
// `floor_height` along it): the point nearest, in least squares, to every
// sensor's line of sight projected onto the floor; when those lines are
// near parallel (a row of sensors looking the same way) or there is one
// sensor, the mean of the points 2.5 m along each sensor's view, on the
// floor.
Eigen::Vector3d RigCentreOnFloor(const Calibration& calibration,
                                 const Eigen::Vector3d& up,
                                 double floor_height);

}  // namespace trimo
