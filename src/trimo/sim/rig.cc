#include "trimo/sim/rig.h"

#include <fmt/format.h>

#include <cmath>

#include "trimo/geometry/depth_sensors.h"

namespace trimo {

Rig RingRig(std::string name, int count, double radius_m, double height_m,
            double first_azimuth_deg, const Eigen::Vector3d& target_in_world) {
  Rig rig;
  rig.name = std::move(name);
  for (int i = 0; i < count; ++i) {
    const double az = (first_azimuth_deg + 360.0 * i / count) * M_PI / 180.0;
    VirtualSensor s;
    s.id = static_cast<uint32_t>(i + 1);
    const Eigen::Vector3d pos(radius_m * std::sin(az), height_m,
                              radius_m * std::cos(az));
    s.world_from_sensor = LookAt(pos, target_in_world);
    rig.sensors.push_back(s);
  }
  return rig;
}

std::vector<std::string> RigPresetNames() {
  return {"thesis4", "thesis3", "ring8", "ringN"};
}

std::string_view SensorModelName(SensorModel model) {
  return model == SensorModel::kAzureKinect ? "azure_kinect" : "kinect_v2";
}

std::optional<SensorModel> SensorModelFromName(std::string_view name) {
  if (name == "kinect_v2") return SensorModel::kKinectV2;
  if (name == "azure_kinect") return SensorModel::kAzureKinect;
  return std::nullopt;
}

void SetSensorModel(SensorModel model, VirtualSensor* sensor) {
  const DepthSensorSpec spec = model == SensorModel::kAzureKinect
                                   ? AzureKinectDepthSpec()
                                   : KinectV2DepthSpec();
  sensor->model = model;
  sensor->camera = spec.camera;
  sensor->min_range_m = spec.min_range_m;
  sensor->max_range_m = spec.max_range_m;
}

StatusOr<Rig> MakeRigPreset(const std::string& name) {
  const Eigen::Vector3d centre(0, 1.0, 0);
  if (name == "thesis4") return RingRig(name, 4, 2.0, 1.0, 45, centre);
  if (name == "thesis3") return RingRig(name, 3, 2.0, 1.0, 0, centre);
  int n = 0;
  if (name.rfind("ring", 0) == 0 && name.size() > 4) {
    try {
      size_t used = 0;
      n = std::stoi(name.substr(4), &used);
      if (used != name.size() - 4) n = 0;
    } catch (...) {
      n = 0;
    }
  }
  if (n >= 1 && n <= 64) {
    Rig rig = RingRig(name, n, 2.6, 0.5, 0, centre);
    for (size_t i = 0; i < rig.sensors.size(); ++i) {
      VirtualSensor& s = rig.sensors[i];
      Eigen::Vector3d pos = s.position();
      pos.y() = i % 2 == 0 ? 0.5 : 2.0;
      const double roll = (i % 2 == 0 ? 2.0 : -2.0) * M_PI / 180.0;
      const Rigid3 look = LookAt(pos, centre);
      s.world_from_sensor =
          Rigid3(look.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                     roll, Eigen::Vector3d::UnitZ())),
                 pos);
    }
    return rig;
  }
  return InvalidArgumentError(
      fmt::format("unknown rig '{}' (presets: thesis4, thesis3, ring8, ringN "
                  "for N = 1..64; "
                  "or a rig file ending in .json)",
                  name));
}

}  // namespace trimo
