#include "trimo/calib/floor_plane.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "trimo/util/option_check.h"

namespace trimo {

Status FloorPlaneOptions::Check() const {
  return CheckOptions({
      {"pixel_stride", static_cast<double>(pixel_stride),
       OptionRange::Within(1, 64)},
      {"iterations", static_cast<double>(iterations),
       OptionRange::Within(1, 100000)},
      {"inlier_m", inlier_m, OptionRange::Positive()},
      {"max_tilt_deg", max_tilt_deg, OptionRange::Within(0, 89)},
      {"min_height_m", min_height_m, OptionRange::NotNegative()},
      {"min_share", min_share, OptionRange::Within(0, 1)},
  });
}

namespace {

// The least-squares plane through points (their centroid, the direction
// of least spread), its normal turned up (toward the sensor at the origin).
FloorPlane FitPlane(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points)
    scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  FloorPlane plane;
  plane.normal = eig.eigenvectors().col(0);
  plane.offset_m = -plane.normal.dot(mean);
  if (plane.offset_m < 0) {
    plane.normal = -plane.normal;
    plane.offset_m = -plane.offset_m;
  }
  double sum_sq = 0;
  for (const Eigen::Vector3d& p : points) {
    const double d = plane.normal.dot(p) + plane.offset_m;
    sum_sq += d * d;
  }
  plane.inliers = static_cast<int>(points.size());
  plane.rms_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return plane;
}

}  // namespace

StatusOr<FloorPlane> FitFloorPlane(const DepthMapView& depth,
                                   const PinholeCamera& camera,
                                   const FloorPlaneOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.depth_mm.size() != static_cast<size_t>(depth.width) *
                                   static_cast<size_t>(depth.height)) {
    return InvalidArgumentError(
        fmt::format("a {} x {} depth image with {} pixels", depth.width,
                    depth.height, depth.depth_mm.size()));
  }
  // The image's pixels in the camera's space; the camera's intrinsics are
  // for its own size, so a smaller image is scaled to it.
  const double su = static_cast<double>(camera.width) / depth.width;
  const double sv = static_cast<double>(camera.height) / depth.height;
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < depth.height; v += options.pixel_stride) {
    for (int u = 0; u < depth.width; u += options.pixel_stride) {
      const uint16_t mm = depth.at(u, v);
      if (mm == 0) continue;
      points.push_back(camera.Unproject((u + 0.5) * su, (v + 0.5) * sv,
                                        1e-3 * static_cast<double>(mm)));
    }
  }
  const double min_inliers =
      std::max(3.0, options.min_share * static_cast<double>(points.size()));
  if (points.size() < 3) {
    return FailedPreconditionError(fmt::format(
        "the depth image has {} pixels with a return: no floor to fit",
        points.size()));
  }
  const double cos_tilt = std::cos(options.max_tilt_deg * M_PI / 180);
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  Eigen::Vector3d best_normal = Eigen::Vector3d::UnitY();
  double best_offset = 0;
  size_t best_count = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d& b = points[pick(rng)];
    const Eigen::Vector3d& c = points[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-6) continue;
    n.normalize();
    if (n.y() < 0) n = -n;
    if (n.y() < cos_tilt) continue;  // a wall, not the floor
    const double offset = -n.dot(a);
    if (offset < options.min_height_m) continue;  // not below the sensor
    size_t count = 0;
    for (const Eigen::Vector3d& p : points)
      count += std::abs(n.dot(p) + offset) < options.inlier_m ? 1 : 0;
    // The largest level plane below the sensor: a box top is smaller, a
    // person's surface is not a plane.
    if (count > best_count) {
      best_count = count;
      best_normal = n;
      best_offset = offset;
    }
  }
  if (static_cast<double>(best_count) < min_inliers) {
    return FailedPreconditionError(fmt::format(
        "no floor in view: the largest level plane below the sensor holds "
        "{} of {} sampled pixels (at least {:.0f} needed)",
        best_count, points.size(), min_inliers));
  }
  // Refined twice on the inliers: the three-point candidate is only as good
  // as its three pixels.
  FloorPlane plane{best_normal, best_offset, 0, 0};
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Vector3d> inliers;
    for (const Eigen::Vector3d& p : points)
      if (std::abs(plane.normal.dot(p) + plane.offset_m) < options.inlier_m)
        inliers.push_back(p);
    if (inliers.size() < 3) break;
    plane = FitPlane(inliers);
  }
  return plane;
}

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

}  // namespace

Eigen::Vector3d RigCentreOnFloor(const Calibration& calibration,
                                 const Eigen::Vector3d& up,
                                 double floor_height) {
  // Least squares over level lines p + s d: sum (I - d d^T) (x - p) = 0,
  // in the floor's plane.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d ahead = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d level =
      Eigen::Matrix3d::Identity() - up * up.transpose();
  int views = 0;
  for (const SensorCalibration& s : calibration.sensors) {
    const Eigen::Vector3d p = level * s.world_from_sensor.translation;
    Eigen::Vector3d d =
        level * (s.world_from_sensor.rotation * Eigen::Vector3d::UnitZ());
    if (d.norm() < 0.1) continue;  // looks straight down
    d.normalize();
    const Eigen::Matrix3d m = level - d * d.transpose();
    a += m;
    b += m * p;
    ahead += p + 2.5 * d;
    ++views;
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  if (views == 0) {
    for (const SensorCalibration& s : calibration.sensors)
      centre += level * s.world_from_sensor.translation;
    centre /=
        std::max<double>(1, static_cast<double>(calibration.sensors.size()));
  } else {
    // In the floor's plane `a` has rank 2 at most; its two level
    // eigenvalues say whether the lines cross (both well above zero).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
    const Eigen::Vector3d& values = eig.eigenvalues();  // ascending
    if (views >= 2 && values(1) > 0.2 * values(2)) {
      // Solved in the level plane: the zero eigenvalue along up is left
      // out.
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int k = 1; k < 3; ++k) {
        const Eigen::Vector3d e = eig.eigenvectors().col(k);
        x += e * (e.dot(b) / values(k));
      }
      centre = x;
    } else {
      centre = ahead / views;
    }
  }
  return level * centre + floor_height * up;
}

Status LevelWithFloorPlanes(const std::map<uint32_t, FloorPlane>& planes,
                            Calibration* calibration) {
  constexpr double kMaxOffDeg = 3;
  constexpr double kMaxOffM = 0.05;
  struct Placed {
    uint32_t sensor_id;
    Eigen::Vector3d normal;  // in the calibration's world
    double height;           // of the floor along the normal
    int inliers;
  };
  std::vector<Placed> placed;
  for (const auto& [id, plane] : planes) {
    const SensorCalibration* s = calibration->Find(id);
    if (s == nullptr || !plane.normal.allFinite() ||
        !std::isfinite(plane.offset_m) || plane.normal.norm() < 0.5)
      continue;
    const Eigen::Vector3d n =
        s->world_from_sensor.rotation * plane.normal.normalized();
    // n . (R^T (x - t)) + offset = 0  <=>  (R n) . x = (R n) . t - offset.
    placed.push_back({id, n,
                      n.dot(s->world_from_sensor.translation) - plane.offset_m,
                      std::max(1, plane.inliers)});
  }
  if (placed.empty()) {
    return FailedPreconditionError(
        "no placed sensor's depth images showed the floor: nothing to level "
        "the world by");
  }
  // The median normal (coordinate-wise, then normalised) and height: one
  // sensor's box top or table does not tilt the rest.
  Eigen::Vector3d median_normal;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c;
    c.reserve(placed.size());
    for (const Placed& p : placed) c.push_back(p.normal[k]);
    median_normal[k] = Median(c);
  }
  median_normal.normalize();
  std::vector<double> heights;
  heights.reserve(placed.size());
  for (const Placed& p : placed) heights.push_back(p.height);
  const double median_height = Median(heights);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  double height = 0, weight = 0;
  std::vector<uint32_t> used, left_out;
  for (const Placed& p : placed) {
    const double off_deg =
        std::acos(std::clamp(p.normal.dot(median_normal), -1.0, 1.0)) * 180 /
        M_PI;
    if (off_deg > kMaxOffDeg || std::abs(p.height - median_height) > kMaxOffM) {
      left_out.push_back(p.sensor_id);
      continue;
    }
    const double w = static_cast<double>(p.inliers);
    up += w * p.normal;
    height += w * p.height;
    weight += w;
    used.push_back(p.sensor_id);
  }
  if (used.empty()) {
    // Two sensors whose floors disagree: neither is the median's.
    return FailedPreconditionError(fmt::format(
        "the floors in the depth images of sensors {} disagree by more than "
        "{:g} degrees or {:g} cm: nothing to level the world by",
        fmt::join(left_out, ", "), kMaxOffDeg, 100 * kMaxOffM));
  }
  up.normalize();
  height /= weight;
  const Eigen::Vector3d origin = RigCentreOnFloor(*calibration, up, height);
  TRIMO_RETURN_IF_ERROR(RebaseWorld(up, origin, calibration));
  calibration->world_frame = WorldFrame::kFloorPlane;
  calibration->world_frame_description = fmt::format(
      "the floor in the depth images of sensor{} {} (no floor marks found){}: "
      "up its normal, origin on it where the sensors' views cross, +z along "
      "sensor {}'s view; set the wand tip on the floor at the origin, +x and "
      "+z for a frame of your own",
      used.size() == 1 ? "" : "s", fmt::join(used, ", "),
      left_out.empty() ? ""
                       : fmt::format(", not sensor{} {} (another plane)",
                                     left_out.size() == 1 ? "" : "s",
                                     fmt::join(left_out, ", ")),
      calibration->sensors.front().sensor_id);
  return Status::Ok();
}

void LevelWithoutFloorMarks(const std::map<uint32_t, FloorPlane>& planes,
                            std::span<const PointSample> people_landmarks,
                            Calibration* calibration) {
  if (calibration->world_frame != WorldFrame::kReferenceSensor) return;
  const std::string camera_frame = calibration->world_frame_description;
  const Status by_floor = LevelWithFloorPlanes(planes, calibration);
  if (by_floor.ok()) return;
  const Status by_people = LevelWithPeople(people_landmarks, calibration);
  if (by_people.ok()) return;
  calibration->world_frame_description =
      fmt::format("{}; not levelled by the floor ({}) nor by people ({})",
                  camera_frame, by_floor.message(), by_people.message());
}

}  // namespace trimo
