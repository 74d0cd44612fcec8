#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "trimo/sim/error_model.h"
#include "trimo/sim/rig.h"
#include "trimo/sim/scene.h"

namespace trimo {

// A depth image as Kinect v2 delivers it: row-major, millimetres of depth
// along the optical axis (z, not range), 0 = no return.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> depth_mm;
  uint16_t at(int u, int v) const {
    return depth_mm[static_cast<size_t>(v) * static_cast<size_t>(width) +
                    static_cast<size_t>(u)];
  }
};

// The static part of the room the depth sensors see.
struct RoomSpec {
  double half_width_x_m = 3.5;  // walls at x = +-half_width_x_m
  double half_depth_z_m = 3.5;  // walls at z = +-half_depth_z_m
  bool walls = true;
  bool floor = true;   // false: an open space, as for the thesis's wand test
  bool people = true;  // draw people as their body capsules
  // Boxes on the floor (clutter): lower and upper corners in world.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes;
  // A few boxes along the walls, as furniture.
  static RoomSpec WithClutter();
};

// Renders what one virtual sensor's depth camera sees: floor, walls,
// clutter, the calibration wand and (optionally) the people, by casting a
// ray per pixel; then applies the Kinect v2 noise model. The room is cast
// once, when the renderer is made (sensors do not move); moving things
// are tested only inside their projected bounding boxes.
//
// Thread-compatible: Render is const; give each thread its own generator.
class DepthRenderer {
 public:
  DepthRenderer(const VirtualSensor& sensor, RoomSpec room,
                DepthNoiseParams noise);

  // Exact depth of the nearest surface per pixel, in metres (0: nothing).
  std::vector<float> RenderClean(const Scene& scene, double t_s) const;
  // RenderClean with noise: lateral (pixels resampled from neighbours
  // displaced by N(0, lateral sigma)), axial N(0, sigma(z)), dropouts,
  // flying pixels at edges, the valid range, and rounding to millimetres.
  DepthImage Render(const Scene& scene, double t_s, std::mt19937_64& rng) const;

 private:
  VirtualSensor sensor_;
  Rigid3 sensor_from_world_;
  RoomSpec room_;
  DepthNoiseParams noise_;
  static constexpr size_t kNormalTableSize = 1 << 16;
  std::vector<float> CastStatic() const;

  std::vector<Eigen::Vector3f> rays_;  // unit ray per pixel, sensor frame
  std::vector<float> static_range_;    // ray distance to the room, per pixel
  std::vector<float> normal_table_;    // standard normal draws
  std::vector<int> lateral_table_;     // pixel offsets, N(0, lateral sigma)
};

}  // namespace trimo
