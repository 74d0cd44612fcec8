#include "trimo/calib/wand_detect.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "trimo/skeleton/facing.h"
#include "trimo/util/option_check.h"

namespace trimo {
namespace {

// The bones of a forearm and a hand: those that end at a wrist or beyond.
bool IsForearmOrHand(JointType child) {
  return IsArmBelowShoulder(child) && child != JointType::kElbowLeft &&
         child != JointType::kElbowRight;
}

constexpr double kDegToRad = M_PI / 180.0;

// Eq. 3.7: the thesis's field-of-view model of Kinect v2's depth camera.
Eigen::Vector3d ThesisPixelTo3d(double u, double v, double depth_m) {
  return {depth_m * std::tan(70.0 * kDegToRad * (u - 256.0) / 512.0),
          -depth_m * std::tan(60.0 * kDegToRad * (v - 212.0) / 424.0), depth_m};
}

// Calls fn(u, v, mm) for every pixel with a return in the square of the
// image that a sphere of `radius_m` centred at `c` (camera space) covers.
template <typename Fn>
void ForEachPixelAround(const PinholeCamera& camera, const DepthMapView& depth,
                        const Eigen::Vector3d& c, double radius_m, Fn&& fn) {
  const auto px = camera.Project(c);
  if (!px) return;
  const double rad_px = camera.fx * radius_m / std::max(c.z() - radius_m, 0.1);
  const int u0 = std::max(0, static_cast<int>(px->x() - rad_px));
  const int u1 =
      std::min(depth.width - 1, static_cast<int>(px->x() + rad_px) + 1);
  const int v0 = std::max(0, static_cast<int>(px->y() - rad_px));
  const int v1 =
      std::min(depth.height - 1, static_cast<int>(px->y() + rad_px) + 1);
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const uint16_t mm = depth.at(u, v);
      if (mm != 0) fn(u, v, mm);
    }
  }
}

}  // namespace

Status ThesisWandOptions::Check() const {
  return CheckOptions({
      {"c_offset", c_offset, {0, 2, true, false}},
      {"wand_diameter_m", wand_diameter_m, {0, 0.5, true, false}},
      {"max_iterations", static_cast<double>(max_iterations),
       OptionRange::Within(1, 10000)},
  });
}

WandDetection DetectWandThesis(const DepthMapView& depth,
                               const ThesisWandOptions& options) {
  WandDetection out;
  const size_t n = depth.depth_mm.size();
  if (n == 0 || n != static_cast<size_t>(depth.width) *
                         static_cast<size_t>(depth.height)) {
    out.why_not = "empty or mis-sized depth image";
    return out;
  }
  // Eq. 3.4, in centimetres.
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i) {
    const uint16_t mm = depth.depth_mm[i];
    d[i] = mm == 0 ? 650.0 : std::clamp(mm / 10.0, 50.0, 650.0);
  }
  std::vector<uint8_t> t(n, 1);
  auto min_max = [&]() {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!t[i]) continue;
      lo = std::min(lo, d[i]);
      hi = std::max(hi, d[i]);
    }
    return std::pair(lo, hi);
  };
  auto [lo, hi] = min_max();
  if (lo >= 650.0) {
    out.why_not = "nothing in range";
    return out;
  }
  const double diameter_cm = options.wand_diameter_m * 100.0;
  int iteration = 0;
  // Algorithm 6.
  while (lo + diameter_cm < hi) {
    if (++iteration > options.max_iterations) {
      out.why_not = "binarization did not converge";
      return out;
    }
    double sum = 0;
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!t[i]) continue;
      sum += d[i];
      ++count;
    }
    const double threshold =
        sum / static_cast<double>(count) * options.c_offset;
    count = 0;
    for (size_t i = 0; i < n; ++i) {
      t[i] = d[i] <= threshold ? 1 : 0;
      count += t[i];
    }
    if (count == 0) {
      out.why_not = "binarization kept no pixel";
      return out;
    }
    std::tie(lo, hi) = min_max();
  }
  int u0 = depth.width, v0 = depth.height, u1 = -1, v1 = -1;
  double sum_cm = 0;
  int count = 0;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const size_t i =
          static_cast<size_t>(v) * static_cast<size_t>(depth.width) +
          static_cast<size_t>(u);
      if (!t[i]) continue;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
      sum_cm += d[i];
      ++count;
    }
  }
  const double depth_m = sum_cm / count / 100.0;
  const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
  Eigen::Vector3d p = ThesisPixelTo3d(um, vm, depth_m);
  // Eq. 3.8: the box's width, x_br - x_ul, at the wand's depth.
  const double width_m = ThesisPixelTo3d(u1, vm, depth_m).x() -
                         ThesisPixelTo3d(u0, vm, depth_m).x();
  p.z() += width_m;
  out.found = true;
  out.tip_in_sensor = p;
  out.pixel_count = count;
  out.pixel_u = um;
  out.pixel_v = vm;
  out.quality = 1;
  return out;
}

WandDetection CombineThesisMeasurements(
    std::span<const WandDetection> measurements, double max_deviation_m) {
  std::vector<Eigen::Vector3d> found;
  for (const WandDetection& m : measurements)
    if (m.found) found.push_back(m.tip_in_sensor);
  WandDetection out;
  if (found.empty()) {
    out.why_not = "no measurement found the wand";
    return out;
  }
  Eigen::Vector3d median;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c;
    c.reserve(found.size());
    for (const auto& p : found) c.push_back(p[k]);
    std::nth_element(c.begin(), c.begin() + static_cast<long>(c.size() / 2),
                     c.end());
    median[k] = c[c.size() / 2];
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int kept = 0;
  for (const auto& p : found) {
    if ((p - median).norm() > max_deviation_m) continue;
    sum += p;
    ++kept;
  }
  if (kept == 0) {
    out.why_not = "the measurements disagree";
    return out;
  }
  out = measurements.front();
  out.found = true;
  out.tip_in_sensor = sum / kept;
  out.quality =
      static_cast<double>(kept) / static_cast<double>(measurements.size());
  return out;
}

Status WandDetector::Options::Check() const {
  return CheckOptions({
      {"foreground_margin_m", foreground_margin_m, OptionRange::Positive()},
      {"neighbour_step_m", neighbour_step_m, OptionRange::Positive()},
      {"min_pixels", static_cast<double>(min_pixels), OptionRange::AtLeast(4)},
      {"ransac_iterations", static_cast<double>(ransac_iterations),
       OptionRange::AtLeast(1)},
      {"shell_tolerance_m", shell_tolerance_m, OptionRange::Positive()},
      {"min_quality", min_quality, OptionRange::Within(0, 1)},
      {"lateral_noise_px", lateral_noise_px, OptionRange::NotNegative()},
      {"person_margin_m", person_margin_m, OptionRange::NotNegative()},
      {"hand_margin_m", hand_margin_m, OptionRange::NotNegative()},
      {"facing_turn_shoulders_deg", facing_turn_shoulders_deg,
       OptionRange::Within(0, 90)},
      {"facing_turn_hips_deg", facing_turn_hips_deg,
       OptionRange::Within(0, 90)},
      {"facing_turn_exponent", facing_turn_exponent,
       OptionRange::Within(0, 20)},
  });
}

WandDetector::WandDetector(PinholeCamera camera, WandGeometry wand)
    : WandDetector(camera, wand, Options()) {}

WandDetector::WandDetector(PinholeCamera camera, WandGeometry wand,
                           Options options)
    : camera_(camera),
      wand_(wand),
      options_(options),
      rng_state_(options.seed * 0x9E3779B97F4A7C15ull + 1) {}

void WandDetector::AddBackground(const DepthMapView& depth) {
  if (depth.width != camera_.width || depth.height != camera_.height) return;
  constexpr size_t kMaxFrames = 15;
  std::vector<uint16_t> frame(depth.depth_mm.begin(), depth.depth_mm.end());
  if (background_samples_.size() == kMaxFrames)
    background_samples_.erase(background_samples_.begin());
  background_samples_.push_back(std::move(frame));
  ++background_frames_;
  UpdateBackground();
  floor_stale_ = true;
}

void WandDetector::UpdateBackground() {
  const size_t n = background_samples_.front().size();
  background_mm_.assign(n, 0);
  std::vector<uint16_t> values;
  for (size_t i = 0; i < n; ++i) {
    values.clear();
    for (const auto& f : background_samples_)
      if (f[i] != 0) values.push_back(f[i]);
    // A pixel that mostly has no return has no background: anything seen
    // there later is foreground.
    if (values.size() * 2 < background_samples_.size()) continue;
    std::nth_element(values.begin(),
                     values.begin() + static_cast<long>(values.size() / 2),
                     values.end());
    background_mm_[i] = values[values.size() / 2];
  }
}

const std::optional<Eigen::Vector4d>& WandDetector::floor() const {
  if (floor_stale_) FitFloor();
  return floor_;
}

void WandDetector::FitFloor() const {
  floor_stale_ = false;
  floor_.reset();
  if (background_mm_.empty()) return;
  const int w = camera_.width, h = camera_.height;
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < h; v += 4)
    for (int u = 0; u < w; u += 4)
      if (const uint16_t mm =
              background_mm_[static_cast<size_t>(v) * static_cast<size_t>(w) +
                             static_cast<size_t>(u)])
        pts.push_back(camera_.Unproject(u, v, mm / 1000.0));
  if (pts.size() < 100) return;
  uint64_t state = options_.seed * 0xD1B54A32D192ED03ull + 7;
  auto next = [&state]() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  };
  // RANSAC over planes that face up and pass below the camera.
  constexpr double kInlier = 0.015;
  size_t best = 0;
  Eigen::Vector4d best_plane = Eigen::Vector4d::Zero();
  for (int it = 0; it < 300; ++it) {
    const Eigen::Vector3d& a = pts[next() % pts.size()];
    const Eigen::Vector3d& b = pts[next() % pts.size()];
    const Eigen::Vector3d& c = pts[next() % pts.size()];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.y() < 0) n = -n;
    const double d = -n.dot(a);
    if (n.y() < std::cos(M_PI / 4) || d <= 0) continue;
    size_t in = 0;
    for (const auto& p : pts)
      if (std::abs(n.dot(p) + d) < kInlier) ++in;
    if (in > best) {
      best = in;
      best_plane << n, d;
    }
  }
  if (best < pts.size() / 20 || best < 100) return;
  // Least squares on the inliers, twice with a tighter band.
  Eigen::Vector4d plane = best_plane;
  for (double band : {kInlier, 0.008}) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<const Eigen::Vector3d*> in;
    for (const auto& p : pts)
      if (std::abs(plane.head<3>().dot(p) + plane[3]) < band) {
        in.push_back(&p);
        mean += p;
      }
    if (in.size() < 50) return;
    mean /= static_cast<double>(in.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d* p : in)
      scatter += (*p - mean) * (*p - mean).transpose();
    Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter)
                            .eigenvectors()
                            .col(0);
    if (n.y() < 0) n = -n;
    plane << n, -n.dot(mean);
  }
  floor_ = plane;
}

void WandDetector::SetPeople(std::span<const Body> bodies) {
  person_bones_.clear();
  // The facing geometry wants +y up: camera space turned so the floor's
  // normal is +y (the sensor stays at the origin).
  const std::optional<Eigen::Vector4d>& plane = floor();
  const Eigen::Vector3d up =
      plane ? Eigen::Vector3d(plane->head<3>()) : Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d level =
      Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  const bool turn_back = options_.facing_turn_shoulders_deg > 0 ||
                         options_.facing_turn_hips_deg > 0;
  for (const Body& b : bodies) {
    JointPositions pose;
    for (int j = 0; j < kJointCount; ++j)
      pose[j] = level * b.joints[j].position_in_sensor;
    // The facing is the hips': SpineBase and both hips must be there.
    const bool facing_known =
        b.joints[JointType::kSpineBase].state != TrackingState::kNotTracked &&
        b.joints[JointType::kHipLeft].state != TrackingState::kNotTracked &&
        b.joints[JointType::kHipRight].state != TrackingState::kNotTracked;
    if (turn_back && facing_known) {
      pose = TurnedBack(pose,
                        FacingTurnOfReported(pose, Eigen::Vector3d::Zero(),
                                             options_.facing_turn_shoulders_deg,
                                             options_.facing_turn_hips_deg,
                                             options_.facing_turn_exponent));
    }
    for (const Bone& bone : Bones()) {
      if (b.joints[bone.parent].state == TrackingState::kNotTracked ||
          b.joints[bone.child].state == TrackingState::kNotTracked)
        continue;
      const bool hand = IsForearmOrHand(bone.child);
      person_bones_.push_back(
          {level.transpose() * pose[bone.parent],
           level.transpose() * pose[bone.child],
           hand ? options_.hand_margin_m : options_.person_margin_m});
    }
  }
}

namespace {

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double f =
      len2 > 1e-12 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + f * ab - p).norm();
}

}  // namespace

WandDetection WandDetector::Detect(const DepthMapView& depth) {
  WandDetection out;
  const int w = camera_.width, h = camera_.height;
  if (depth.width != w || depth.height != h ||
      depth.depth_mm.size() !=
          static_cast<size_t>(w) * static_cast<size_t>(h)) {
    out.why_not = "depth image size does not match the sensor's intrinsics";
    return out;
  }
  const size_t n = depth.depth_mm.size();
  const bool have_background = !background_mm_.empty();
  const double margin_mm = options_.foreground_margin_m * 1000.0;
  label_.assign(n, -1);
  // -2: background or no return; -1: foreground not yet labelled.
  for (size_t i = 0; i < n; ++i) {
    const uint16_t mm = depth.depth_mm[i];
    bool fg = mm != 0;
    if (fg && have_background && background_mm_[i] != 0)
      fg = mm + margin_mm < background_mm_[i];
    if (!fg) label_[i] = -2;
  }
  const double step_mm = options_.neighbour_step_m * 1000.0;
  const double r = wand_.tip_radius_m;
  auto next_random = [this]() {
    rng_state_ ^= rng_state_ << 13;
    rng_state_ ^= rng_state_ >> 7;
    rng_state_ ^= rng_state_ << 17;
    return rng_state_;
  };
  // Label every component first: the tests of a candidate look at what
  // lies around it, and single pixels of noise (a floor seen at a grazing
  // angle) say nothing about it.
  components_.clear();
  for (size_t seed = 0; seed < n; ++seed) {
    if (label_[seed] != -1) continue;
    const int32_t lab = static_cast<int32_t>(components_.size());
    std::vector<int32_t>& members = components_.emplace_back();
    stack_.clear();
    stack_.push_back(static_cast<int32_t>(seed));
    label_[seed] = lab;
    while (!stack_.empty()) {
      const int32_t i = stack_.back();
      stack_.pop_back();
      members.push_back(i);
      const int u = i % w, v = i / w;
      const double di = depth.depth_mm[static_cast<size_t>(i)];
      const int nu[4] = {u - 1, u + 1, u, u};
      const int nv[4] = {v, v, v - 1, v + 1};
      for (int k = 0; k < 4; ++k) {
        if (nu[k] < 0 || nv[k] < 0 || nu[k] >= w || nv[k] >= h) continue;
        const int32_t j = nv[k] * w + nu[k];
        if (label_[j] != -1) continue;
        if (std::abs(depth.depth_mm[j] - di) > step_mm) continue;
        label_[j] = lab;
        stack_.push_back(j);
      }
    }
  }
  // Pieces smaller than this are noise to the tests around a candidate.
  constexpr size_t kMinPiece = 4;
  // The foreground around a sphere centred at c, between 1.3 and 2.5
  // radii from it: what the sphere is attached to. From the whole
  // foreground, not only the candidate's component: far off, noise breaks
  // the shaft into pieces, and a piece from its middle has more shaft on
  // both sides, where the tip has it on one. Lateral noise moves a pixel's
  // depth to a neighbour's and scatters a sphere's pixels around its
  // outline: the band starts beyond the scatter.
  auto collect_band = [&](const Eigen::Vector3d& c) {
    const double lateral_m =
        options_.lateral_noise_px * std::max(c.z(), 0.1) / camera_.fx;
    const double band_in = 1.3 * r + 2 * lateral_m;
    const double band_out = 2.5 * r + 2 * lateral_m;
    band_points_.clear();
    ForEachPixelAround(camera_, depth, c, band_out, [&](int u, int v, int mm) {
      const int32_t lab =
          label_[static_cast<size_t>(v) * static_cast<size_t>(w) +
                 static_cast<size_t>(u)];
      if (lab < 0 || components_[static_cast<size_t>(lab)].size() < kMinPiece)
        return;
      const Eigen::Vector3d p = camera_.Unproject(u, v, mm / 1000.0);
      const double dist = (p - c).norm();
      if (dist <= band_in || dist >= band_out) return;
      // Behind the sphere, on a ray through its outline: a flying pixel
      // between the tip and what is behind it (the floor under a floor
      // mark), not something the tip is attached to.
      const Eigen::Vector3d ray = p.normalized();
      if ((c - c.dot(ray) * ray).norm() < r + 2 * lateral_m &&
          p.norm() > c.norm() - 0.5 * r)
        return;
      band_points_.push_back(p);
    });
  };
  double best_quality = -1;
  int candidates = 0;
  int on_people = 0;  // round enough, but on a person
  for (const std::vector<int32_t>& members : components_) {
    if (static_cast<int>(members.size()) < options_.min_pixels) continue;
    double z_sum = 0;
    for (int32_t i : members) z_sum += depth.depth_mm[static_cast<size_t>(i)];
    const double z_mean = z_sum / static_cast<double>(members.size()) / 1000.0;
    // Pixels a whole sphere of the tip's radius covers at this depth.
    const double expected =
        M_PI * (camera_.fx * r / z_mean) * (camera_.fy * r / z_mean);
    if (static_cast<double>(members.size()) < 0.25 * expected) continue;
    ++candidates;
    // Back-project (at most ~800 points, evenly strided).
    const size_t stride = std::max<size_t>(1, members.size() / 800);
    points_.clear();
    for (size_t k = 0; k < members.size(); k += stride) {
      const int32_t i = members[k];
      const int32_t column = i % w, row = i / w;  // the pixel's own indices
      points_.push_back(camera_.Unproject(
          column, row,
          static_cast<double>(depth.depth_mm[static_cast<size_t>(i)]) /
              1000.0));
    }
    const size_t m = points_.size();
    if (m < 4) continue;
    const double tol = options_.shell_tolerance_m;
    // A long component is the wand's shaft with the tip at one end: only
    // spheres at an end of it count (not the middle of the shaft).
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : points_) centroid += p / static_cast<double>(m);
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points_)
      scatter += (p - centroid) * (p - centroid).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d main_axis = eig.eigenvectors().col(2);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : points_) {
      const double x = (p - centroid).dot(main_axis);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const bool elongated = hi - lo > 5 * r;
    // Which end a sphere is at (0 or 1), or -1 for neither. Each end gets
    // its own candidate: far off, the shaft's bare end can hold more of a
    // sphere's points than the tip, and only the rest of the tests tell.
    auto end_of = [&](const Eigen::Vector3d& c) {
      if (!elongated) return 0;
      const double x = (c - centroid).dot(main_axis);
      if (x - lo < 2 * r) return 0;
      if (hi - x < 2 * r) return 1;
      return -1;
    };
    auto count_inliers = [&](const Eigen::Vector3d& c) {
      int in = 0;
      for (const auto& p : points_)
        if (std::abs((p - c).norm() - r) < tol) ++in;
      return in;
    };
    Eigen::Vector3d end_c[2] = {Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Zero()};
    int end_in[2] = {0, 0};
    for (int it = 0; it < options_.ransac_iterations; ++it) {
      // The other two points near the first: a component may hold the
      // whole shaft, and three points must all lie on the tip.
      const Eigen::Vector3d& pa = points_[next_random() % m];
      auto near_pa = [&]() -> const Eigen::Vector3d* {
        for (int tries = 0; tries < 40; ++tries) {
          const Eigen::Vector3d& p = points_[next_random() % m];
          const double d2 = (p - pa).squaredNorm();
          if (d2 < 4 * r * r && d2 > 1e-8) return &p;
        }
        return nullptr;
      };
      const Eigen::Vector3d* pb_ptr = near_pa();
      const Eigen::Vector3d* pc_ptr = near_pa();
      if (!pb_ptr || !pc_ptr) continue;
      const Eigen::Vector3d& pb = *pb_ptr;
      const Eigen::Vector3d& pc = *pc_ptr;
      const Eigen::Vector3d a = pb - pa, b = pc - pa;
      const Eigen::Vector3d axb = a.cross(b);
      const double axb2 = axb.squaredNorm();
      if (axb2 < 1e-12) continue;
      const Eigen::Vector3d o = pa + (a.squaredNorm() * b.cross(axb) +
                                      b.squaredNorm() * axb.cross(a)) /
                                         (2 * axb2);
      const double rho2 = (o - pa).squaredNorm();
      if (rho2 > r * r) continue;
      const Eigen::Vector3d normal = axb / std::sqrt(axb2);
      const double off = std::sqrt(r * r - rho2);
      // The camera sees the near side: the centre is the farther candidate.
      Eigen::Vector3d c = o + off * normal;
      const Eigen::Vector3d c2 = o - off * normal;
      if (c2.norm() > c.norm()) c = c2;
      const int end = end_of(c);
      if (end < 0) continue;
      const int in = count_inliers(c);
      if (in > end_in[end]) {
        end_in[end] = in;
        end_c[end] = c;
      }
    }
    for (int end = 0; end < 2; ++end) {
      if (end_in[end] < 4) continue;
      const Eigen::Vector3d best_c = end_c[end];
      // The fit uses every pixel on the sphere's camera-facing shell, not only
      // the foreground's: where the tip touches something (the floor) the
      // background test cuts its lower part off and would bias the centre.
      fit_points_.clear();
      // Where the shaft leaves the sphere (within 35 degrees of it) its
      // surface is near the shell too; those pixels are left out.
      collect_band(best_c);
      Eigen::Vector3d shaft_dir = Eigen::Vector3d::Zero();
      for (const auto& p : band_points_) shaft_dir += (p - best_c).normalized();
      const bool has_shaft =
          band_points_.size() >= 10 && shaft_dir.norm() > 1e-9;
      if (has_shaft) shaft_dir.normalize();
      ForEachPixelAround(
          camera_, depth, best_c, 1.3 * r, [&](int u, int v, int mm) {
            const Eigen::Vector3d p = camera_.Unproject(u, v, mm / 1000.0);
            const Eigen::Vector3d d = p - best_c;
            if (std::abs(d.norm() - r) > 2 * tol || d.dot(p) > 0) return;
            if (has_shaft && d.dot(shaft_dir) > 0.82 * d.norm()) return;
            fit_points_.push_back(p);
          });
      const std::vector<Eigen::Vector3d>& fit =
          fit_points_.size() >= 4 ? fit_points_ : points_;
      // Gauss-Newton on the centre, radius fixed, over the shell's points.
      Eigen::Vector3d c = best_c;
      for (int it = 0; it < 6; ++it) {
        Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
        Eigen::Vector3d jte = Eigen::Vector3d::Zero();
        for (const auto& p : fit) {
          const Eigen::Vector3d d = p - c;
          const double dist = d.norm();
          const double e = dist - r;
          if (std::abs(e) > 2 * tol || dist < 1e-9) continue;
          const Eigen::Vector3d j = -d / dist;
          jtj += j * j.transpose();
          jte += j * e;
        }
        const Eigen::Vector3d step = jtj.ldlt().solve(-jte);
        if (!step.allFinite()) break;
        c += step;
        if (step.norm() < 1e-6) break;
      }
      // On a person the body tracker sees: a hand, a foot, a head.
      const bool on_person = std::any_of(
          person_bones_.begin(), person_bones_.end(), [&](const auto& bone) {
            return DistanceToSegment(c, bone.a, bone.b) < bone.margin_m;
          });
      if (on_person) {
        ++on_people;
        continue;
      }
      int inliers = 0, near = 0;
      for (const auto& p : points_) {
        const double dist = (p - c).norm();
        if (dist < 1.5 * r) ++near;
        if (std::abs(dist - r) < tol) ++inliers;
      }
      if (near == 0) continue;
      const double shell = static_cast<double>(inliers) / near;
      // Counted over the shell's pixels too, foreground or not: a tip on
      // the floor shows all of its upper side, though the background test
      // cuts its lower part off the component.
      int shell_pixels = 0;
      for (const auto& p : fit_points_)
        if (std::abs((p - c).norm() - r) < tol) ++shell_pixels;
      const double shown =
          std::max(static_cast<double>(inliers) * static_cast<double>(stride),
                   static_cast<double>(shell_pixels)) /
          expected;
      const double round = shell * std::min(1.0, shown / 0.45);
      // The tests below only lower the quality, and each walks the pixels
      // around the sphere: not for a candidate that cannot win.
      if (round <= best_quality) continue;
      // What the sphere is attached to: the wand's tip sits on a thinner
      // shaft, a hand or a foot on a limb about as thick as itself. Points
      // between 1.3 and 2.5 radii from the centre must lie close to one
      // line through it, on one side.
      collect_band(c);
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      for (const auto& p : band_points_) axis += (p - c).normalized();
      const int band = static_cast<int>(band_points_.size());
      double neck = 1;
      // A few points (the shaft split off by a depth step) say nothing.
      if (band >= 10 && axis.norm() > 1e-9) {
        // All of them one way from the centre: the mean of their
        // directions is nearly a unit vector (0.9 or more for a shaft).
        const double one_way = axis.norm() / band;
        axis.normalize();
        double perp2 = 0;
        for (const auto& p : band_points_) {
          const Eigen::Vector3d d = p - c;
          perp2 += (d - d.dot(axis) * axis).squaredNorm();
        }
        const double perp = std::sqrt(perp2 / band);
        const double thin = 0.5 * wand_.shaft_diameter_m;
        // Full credit up to the shaft's radius plus 1 cm (noise and flying
        // pixels), none past 1.8 cm; a limb's surface is 3.5 cm or more out.
        neck = std::clamp((thin + 0.018 - perp) / 0.008, 0.0, 1.0) *
               std::clamp((one_way - 0.5) / 0.3, 0.0, 1.0);
      }
      // How much of a sphere the image shows here, against a whole one:
      // every pixel (foreground or not, so that a tip on the floor is not
      // cut short) whose point lies within 1.5 radii of the centre. The
      // shaft's bare end, which can fit a sphere's shell as well as the
      // tip far off, shows half as much.
      int inside = 0;
      ForEachPixelAround(camera_, depth, c, 1.5 * r, [&](int u, int v, int mm) {
        if ((camera_.Unproject(u, v, mm / 1000.0) - c).squaredNorm() <
            2.25 * r * r)
          ++inside;
      });
      const double size = static_cast<double>(inside) / expected;
      const double whole = std::clamp((size - 0.75) / 0.2, 0.0, 1.0);
      const double quality = round * neck * whole;
      if (quality > best_quality) {
        best_quality = quality;
        out.tip_in_sensor = c;
        out.quality = quality;
        out.pixel_count = static_cast<int>(members.size());
        if (auto px = camera_.Project(c)) {
          out.pixel_u = px->x();
          out.pixel_v = px->y();
        }
      }
    }
  }
  if (best_quality >= options_.min_quality) {
    out.found = true;
    if (const auto& f = floor()) {
      const Eigen::Vector3d up = f->head<3>();
      const double above = up.dot(out.tip_in_sensor) + (*f)[3] - r;
      if (std::abs(above) < 0.025) out.tip_in_sensor -= above * up;
    }
    return out;
  }
  out.found = false;
  out.why_not =
      candidates == 0 ? "no foreground blob the size of the wand's tip"
      : on_people > 0 ? "the only round things are on a person in view"
                      : "no blob is round enough to be the wand's tip";
  return out;
}

}  // namespace trimo
