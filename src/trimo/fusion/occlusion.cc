#include "trimo/fusion/occlusion.h"

#include <algorithm>
#include <numeric>

namespace trimo {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();  // "VectorProduct" of eq. 3.32
}

constexpr int kNotTrackedShade = 1000;

}  // namespace

bool SegmentsCross(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                   const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) {
  if (std::min(p1.x(), p2.x()) - std::max(q1.x(), q2.x()) > 0) return false;
  if (std::min(q1.x(), q2.x()) - std::max(p1.x(), p2.x()) > 0) return false;
  if (std::min(p1.y(), p2.y()) - std::max(q1.y(), q2.y()) > 0) return false;
  if (std::min(q1.y(), q2.y()) - std::max(p1.y(), p2.y()) > 0) return false;
  const Eigen::Vector2d q = q2 - q1, p = p2 - p1;
  if (Cross(p1 - q1, q) * Cross(p2 - q1, q) >= 0) return false;
  if (Cross(q1 - p1, p) * Cross(q2 - p1, p) >= 0) return false;
  return true;
}

JointArray<int> OcclusionCounts(const Body& body, const PinholeCamera& camera) {
  JointArray<int> shade{};
  JointArray<Eigen::Vector2d> px;
  JointArray<bool> ok{};
  for (int j = 0; j < kJointCount; ++j) {
    const JointObservation& o = body.joints[j];
    if (o.state == TrackingState::kNotTracked) {
      shade[j] = kNotTrackedShade;
      continue;
    }
    if (o.state == TrackingState::kInferred) ++shade[j];
    if (auto p = camera.Project(o.position_in_sensor)) {
      px[j] = *p;
      ok[j] = true;
    }
  }
  const auto& bones = Bones();
  for (size_t a = 0; a < bones.size(); ++a) {
    for (size_t b = a + 1; b < bones.size(); ++b) {
      const Bone& u = bones[a];
      const Bone& v = bones[b];
      if (u.parent == v.parent || u.parent == v.child || u.child == v.parent ||
          u.child == v.child) {
        continue;
      }
      const int u0 = Index(u.parent), u1 = Index(u.child), v0 = Index(v.parent),
                v1 = Index(v.child);
      if (!ok[u0] || !ok[u1] || !ok[v0] || !ok[v1]) continue;
      if (!SegmentsCross(px[u0], px[u1], px[v0], px[v1])) continue;
      // "The sequence of crossed segments is determined by the spatial"
      // depth: at the crossing, the nearer bone hides the farther one.
      // Find the crossing's parameter on each bone and compare depths.
      const Eigen::Vector2d r = px[u1] - px[u0], s = px[v1] - px[v0];
      const double denom = r.x() * s.y() - r.y() * s.x();
      if (std::abs(denom) < 1e-12) continue;
      const Eigen::Vector2d qp = px[v0] - px[u0];
      const double t = (qp.x() * s.y() - qp.y() * s.x()) / denom;
      const double w = (qp.x() * r.y() - qp.y() * r.x()) / denom;
      const auto z = [&](int j) {
        return body.joints[j].position_in_sensor.z();
      };
      const double zu = z(u0) + t * (z(u1) - z(u0));
      const double zv = z(v0) + w * (z(v1) - z(v0));
      const int hidden0 = zu > zv ? u0 : v0;
      const int hidden1 = zu > zv ? u1 : v1;
      ++shade[static_cast<size_t>(hidden0)];
      ++shade[static_cast<size_t>(hidden1)];
    }
  }
  return shade;
}

std::vector<int> SelectViewsByOcclusion(std::span<const int> shade) {
  const int n = static_cast<int>(shade.size());
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return shade[static_cast<size_t>(a)] < shade[static_cast<size_t>(b)];
  });
  int available = 0;
  while (available < n &&
         shade[static_cast<size_t>(order[static_cast<size_t>(available)])] <= 0)
    ++available;
  available = std::max({available, n / 2, std::min(n, 1)});
  // Never pass on views the tracker did not report at all.
  while (
      available > 1 &&
      shade[static_cast<size_t>(order[static_cast<size_t>(available - 1)])] >=
          kNotTrackedShade) {
    --available;
  }
  order.resize(static_cast<size_t>(available));
  return order;
}

}  // namespace trimo
