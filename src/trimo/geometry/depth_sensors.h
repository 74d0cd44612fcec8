#pragma once

#include "trimo/geometry/camera.h"

namespace trimo {

// What a depth sensor model's depth camera is and how far it sees: what
// the simulator's virtual sensors and an import's handshakes say of it.
struct DepthSensorSpec {
  PinholeCamera camera;
  double min_range_m = 0.5;
  double max_range_m = 4.5;
};

// Kinect v2 (its specification; PinholeCamera's defaults).
inline DepthSensorSpec KinectV2DepthSpec() { return {}; }

// Azure Kinect (and Orbbec Femto): the narrow-field unbinned depth mode the
// body tracker is usually run on, 640 x 576 pixels, 0.5-3.86 m.
inline DepthSensorSpec AzureKinectDepthSpec() {
  DepthSensorSpec s;
  s.camera.fx = s.camera.fy = 504.0;
  s.camera.cx = 320.0;
  s.camera.cy = 288.0;
  s.camera.width = 640;
  s.camera.height = 576;
  s.max_range_m = 3.86;
  return s;
}

}  // namespace trimo
