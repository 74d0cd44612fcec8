#include "trimo/sim/depth_render.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trimo {
namespace {

// Pixel (u, v) of a row-major image `width` pixels wide, computed in
// size_t (an int product would overflow first on a large image).
size_t PixelIndex(int u, int v, int width) {
  return static_cast<size_t>(v) * static_cast<size_t>(width) +
         static_cast<size_t>(u);
}

struct PixelBox {
  int u0, v0, u1, v1;  // inclusive-exclusive
  bool empty() const { return u0 >= u1 || v0 >= v1; }
};

// Pixels that a sphere (centre in sensor frame, radius) can cover.
PixelBox SphereBox(const PinholeCamera& cam, const Eigen::Vector3d& c,
                   double r) {
  const PixelBox all{0, 0, cam.width, cam.height};
  if (c.z() - r < 0.05) return c.z() + r < 0.05 ? PixelBox{0, 0, 0, 0} : all;
  // Conservative: project the centre and grow by the radius at the
  // nearest depth, plus the perspective growth term.
  const double zn = c.z() - r;
  const double ru = cam.fx * r / zn * 1.05 + 2;
  const double rv = cam.fy * r / zn * 1.05 + 2;
  const double u = cam.cx + cam.fx * c.x() / c.z();
  const double v = cam.cy - cam.fy * c.y() / c.z();
  const double du = std::abs(cam.fx * c.x() * (1.0 / zn - 1.0 / c.z()));
  const double dv = std::abs(cam.fy * c.y() * (1.0 / zn - 1.0 / c.z()));
  // Not clipped to the image: a union of boxes must see parts outside it.
  auto to_int = [](double x) {
    return static_cast<int>(std::clamp(x, -1e6, 1e6));
  };
  return {to_int(std::floor(u - ru - du)), to_int(std::floor(v - rv - dv)),
          to_int(std::ceil(u + ru + du)) + 1,
          to_int(std::ceil(v + rv + dv)) + 1};
}

PixelBox ClipToImage(PixelBox b, const PinholeCamera& cam) {
  b.u0 = std::max(b.u0, 0);
  b.v0 = std::max(b.v0, 0);
  b.u1 = std::min(b.u1, cam.width);
  b.v1 = std::min(b.v1, cam.height);
  return b;
}

PixelBox Union(const PixelBox& a, const PixelBox& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.u0, b.u0), std::min(a.v0, b.v0), std::max(a.u1, b.u1),
          std::max(a.v1, b.v1)};
}

}  // namespace

RoomSpec RoomSpec::WithClutter() {
  RoomSpec r;
  r.boxes = {{{2.4, 0, -3.5}, {3.5, 0.8, -2.8}},  // desk
             {{-3.5, 0, 1.5}, {-2.9, 1.9, 2.4}},  // cupboard
             {{-0.6, 0, 3.0}, {0.6, 0.45, 3.5}},  // bench
             {{-3.0, 0, -3.5}, {-2.2, 1.2, -3.1}}};
  return r;
}

DepthRenderer::DepthRenderer(const VirtualSensor& sensor, RoomSpec room,
                             DepthNoiseParams noise)
    : sensor_(sensor),
      sensor_from_world_(sensor.world_from_sensor.Inverse()),
      room_(std::move(room)),
      noise_(noise) {
  const PinholeCamera& cam = sensor_.camera;
  rays_.resize(static_cast<size_t>(cam.width) *
               static_cast<size_t>(cam.height));
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      rays_[PixelIndex(u, v, cam.width)] = cam.Ray(u, v).cast<float>();
    }
  }
  // The room does not move and neither does the sensor: cast its rays once.
  static_range_ = CastStatic();
  // A table of standard normal draws, indexed by fast random bits, keeps the
  // per-pixel noise cheap (the table is deterministic: a fixed seed).
  std::mt19937_64 table_rng(0x6e6f697365ULL);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  normal_table_.resize(kNormalTableSize);
  lateral_table_.resize(kNormalTableSize);
  for (size_t i = 0; i < kNormalTableSize; ++i) {
    normal_table_[i] = n01(table_rng);
    lateral_table_[i] =
        static_cast<int>(std::lround(noise_.lateral_sigma_px * n01(table_rng)));
  }
}

std::vector<float> DepthRenderer::CastStatic() const {
  const size_t n = rays_.size();
  std::vector<float> range(n, std::numeric_limits<float>::infinity());
  const Eigen::Matrix3d world_from_sensor =
      sensor_.world_from_sensor.RotationMatrix();
  const Eigen::Vector3d origin = sensor_.position();
  std::vector<std::pair<Eigen::Vector3d, double>> planes;
  if (room_.floor) planes.push_back({Eigen::Vector3d::UnitY(), 0.0});
  if (room_.walls) {
    planes.push_back({Eigen::Vector3d::UnitX(), room_.half_width_x_m});
    planes.push_back({Eigen::Vector3d::UnitX(), -room_.half_width_x_m});
    planes.push_back({Eigen::Vector3d::UnitZ(), room_.half_depth_z_m});
    planes.push_back({Eigen::Vector3d::UnitZ(), -room_.half_depth_z_m});
  }
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = world_from_sensor * rays_[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [normal, offset] : planes) {
      if (auto s = RayPlane(origin, d, normal, offset))
        best = std::min(best, *s);
    }
    for (const auto& [lo, hi] : room_.boxes) {
      if (auto s = RayBox(origin, d, lo, hi)) best = std::min(best, *s);
    }
    range[i] = static_cast<float>(best);
  }
  return range;
}

std::vector<float> DepthRenderer::RenderClean(const Scene& scene,
                                              double t_s) const {
  const PinholeCamera& cam = sensor_.camera;
  const size_t n = rays_.size();
  std::vector<float> range = static_range_;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  auto raster = [&](const PixelBox& unclipped, auto&& hit) {
    const PixelBox box = ClipToImage(unclipped, cam);
    for (int v = box.v0; v < box.v1; ++v) {
      for (int u = box.u0; u < box.u1; ++u) {
        const size_t i = PixelIndex(u, v, cam.width);
        const auto s = hit(rays_[i].cast<double>());
        if (s && *s < range[i]) range[i] = static_cast<float>(*s);
      }
    }
  };
  auto raster_capsule = [&](const Capsule& c_world) {
    const Capsule c{sensor_from_world_ * c_world.a,
                    sensor_from_world_ * c_world.b, c_world.radius};
    // A capsule is the hull of its end spheres: their boxes bound it.
    const PixelBox box =
        Union(SphereBox(cam, c.a, c.radius), SphereBox(cam, c.b, c.radius));
    raster(box,
           [&](const Eigen::Vector3d& d) { return RayCapsule(zero, d, c); });
  };
  if (scene.WandPresent(t_s)) {
    const WandSpec& w = *scene.wand();
    const Eigen::Vector3d tip = w.TipAt(t_s);
    raster_capsule({tip, tip + w.ShaftDirectionAt(t_s) * w.shaft_length_m,
                    0.5 * w.shaft_diameter_m});
    const Eigen::Vector3d c = sensor_from_world_ * tip;
    raster(SphereBox(cam, c, w.tip_radius_m), [&](const Eigen::Vector3d& d) {
      return RaySphere(zero, d, c, w.tip_radius_m);
    });
  }
  if (room_.people) {
    const Scene::Snapshot snap = scene.At(t_s);
    for (const auto& capsules : snap.capsules) {
      for (const Capsule& c : capsules) raster_capsule(c);
    }
  }
  // Range along the ray to depth along the optical axis.
  for (size_t i = 0; i < n; ++i) {
    range[i] = std::isfinite(range[i]) ? range[i] * rays_[i].z() : 0.0f;
  }
  return range;
}

namespace {

// xoshiro256** (Blackman and Vigna): fast, good enough for pixel noise.
class FastRng {
 public:
  explicit FastRng(uint64_t seed) {
    for (auto& x : s_) {
      seed += 0x9e3779b97f4a7c15ull;
      uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      x = z ^ (z >> 31);
    }
  }
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace

DepthImage DepthRenderer::Render(const Scene& scene, double t_s,
                                 std::mt19937_64& rng) const {
  const PinholeCamera& cam = sensor_.camera;
  const std::vector<float> clean = RenderClean(scene, t_s);
  const int w = cam.width, h = cam.height;
  const size_t n = clean.size();
  // Per pixel, the depth of the neighbour across a depth edge (the one that
  // differs most), or 0: where a mixed ("flying") pixel can appear.
  const float edge = static_cast<float>(noise_.flying_pixel_edge_m);
  std::vector<float> partner(n, 0.0f);
  if (noise_.flying_pixel_probability > 0) {
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const size_t i = PixelIndex(u, v, w);
        const float z = clean[i];
        if (z <= 0) continue;
        float best = 0, best_diff = edge;
        auto consider = [&](size_t k) {
          const float q = clean[k];
          const float diff = std::abs(q - z);
          if (q > 0 && diff > best_diff) {
            best = q;
            best_diff = diff;
          }
        };
        if (u + 1 < w) consider(i + 1);
        if (u > 0) consider(i - 1);
        if (v + 1 < h) consider(i + static_cast<size_t>(w));
        if (v > 0) consider(i - static_cast<size_t>(w));
        partner[i] = best;
      }
    }
  }
  FastRng fast(rng());
  const uint64_t mask = kNormalTableSize - 1;
  // Thresholds on 53 random bits for the Bernoulli draws.
  const auto threshold = [](double p) {
    return static_cast<uint64_t>(std::clamp(p, 0.0, 1.0) * 0x1.0p53);
  };
  const uint64_t dropout = threshold(noise_.dropout_probability);
  const uint64_t flying = threshold(noise_.flying_pixel_probability);
  const float a = static_cast<float>(1e-3 * noise_.axial_a_mm);
  const float b = static_cast<float>(1e-3 * noise_.axial_b_mm);
  const float c = static_cast<float>(1e-3 * noise_.axial_c_mm);
  const float z_min = static_cast<float>(sensor_.min_range_m);
  const float z_max = static_cast<float>(sensor_.max_range_m);
  DepthImage out;
  out.width = w;
  out.height = h;
  out.depth_mm.assign(n, 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const uint64_t bits = fast.Next();
      // Lateral noise: this pixel shows a neighbour's surface.
      const int su = std::clamp(u + lateral_table_[bits & mask], 0, w - 1);
      const int sv =
          std::clamp(v + lateral_table_[(bits >> 16) & mask], 0, h - 1);
      const size_t src = PixelIndex(su, sv, w);
      float z = clean[src];
      if (z <= 0) continue;
      const uint64_t more = fast.Next();
      if (partner[src] > 0 && (more >> 11) < flying) {
        z += static_cast<float>(fast.Uniform()) * (partner[src] - z);
      }
      z += (a + b * z + c * z * z) * normal_table_[(bits >> 32) & mask];
      if ((fast.Next() >> 11) < dropout) continue;
      if (z < z_min || z > z_max) continue;
      out.depth_mm[PixelIndex(u, v, w)] =
          static_cast<uint16_t>(std::lround(z * 1000.0f));
    }
  }
  return out;
}

}  // namespace trimo
