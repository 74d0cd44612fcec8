#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "trimo/geometry/camera.h"
#include "trimo/geometry/rigid3.h"
#include "trimo/util/status.h"

namespace trimo {

// One simulated depth sensor with body tracking (Kinect v2 class).
// The depth sensors the simulator has: their depth camera, range and body
// tracker's errors (SimulationParamsFor).
enum class SensorModel { kKinectV2, kAzureKinect };
std::string_view SensorModelName(SensorModel model);  // kinect_v2, azure_kinect
std::optional<SensorModel> SensorModelFromName(std::string_view name);

struct VirtualSensor {
  uint32_t id = 1;
  SensorModel model = SensorModel::kKinectV2;
  Rigid3 world_from_sensor;
  PinholeCamera camera;      // Kinect v2 depth intrinsics by default
  double min_range_m = 0.5;  // Kinect v2 specification
  double max_range_m = 4.5;

  Eigen::Vector3d position() const { return world_from_sensor.translation; }
};

// Where the sensors stand. World: +y up, floor at y = 0, the capture
// volume centred on the origin.
struct Rig {
  std::string name;
  std::vector<VirtualSensor> sensors;
};

// Named rigs:
//   thesis4  4 sensors on a 2 m radius at 1.0 m height, 90 degrees apart
//            (at 45, 135, 225, 315 degrees), looking at (0, 1.0, 0): the
//            thesis's layout (section 4.1)
//   thesis3  3 sensors on the same circle, 120 degrees apart (for the
//            geometric method, which uses 3)
//   ring8    8 sensors on a 2.6 m radius at heights alternating 0.5 m and
//            2.0 m, pitched at the centre, with 2 degrees of roll either way
//   ringN    N sensors (1 to 64) like ring8
std::vector<std::string> RigPresetNames();
StatusOr<Rig> MakeRigPreset(const std::string& name);

// Makes `sensor` one of `model`: its depth camera and range (Azure Kinect:
// the narrow-field unbinned depth mode the body tracker is run on, 640 x
// 576 pixels, f = 504 px, 0.5-3.86 m).
void SetSensorModel(SensorModel model, VirtualSensor* sensor);

// N sensors evenly around a circle of `radius_m` at `height_m`, all
// looking at `target_in_world`, the first at azimuth `first_azimuth_deg`
// (measured from +z toward +x).
Rig RingRig(std::string name, int count, double radius_m, double height_m,
            double first_azimuth_deg, const Eigen::Vector3d& target_in_world);

}  // namespace trimo
