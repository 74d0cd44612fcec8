#include "trimo/skeleton/tracker_statistics.h"

#include <algorithm>
#include <cmath>

#include "trimo/util/quantile.h"

namespace trimo {
namespace {

// 1.4826 x the median absolute deviation: the sigma of a Gaussian.
double RobustSpread(const std::vector<double>& v) {
  if (v.empty()) return 0;
  const double centre = Median(v);
  std::vector<double> dev(v.size());
  for (size_t i = 0; i < v.size(); ++i) dev[i] = std::abs(v[i] - centre);
  return 1.4826 * Median(std::move(dev));
}

double StandardDeviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double sum2 = 0;
  for (double x : v) sum2 += (x - mean) * (x - mean);
  return std::sqrt(sum2 / static_cast<double>(v.size() - 1));
}

bool Tracked(const Body& b, int joint) {
  return b.joints[joint].state == TrackingState::kTracked;
}

}  // namespace

TrackerStatistics MeasureTrackerStream(const std::vector<BodyFrame>& frames) {
  TrackerStatistics out;
  out.frames = static_cast<int64_t>(frames.size());
  std::array<std::vector<double>, 3> d;
  int64_t inferred = 0;
  for (const BodyFrame& f : frames) {
    if (f.bodies.empty()) continue;
    ++out.body_frames;
    for (const JointObservation& j : f.bodies[0].joints) {
      ++out.joint_samples;
      inferred += j.state == TrackingState::kInferred ? 1 : 0;
    }
  }
  out.inferred_share = out.joint_samples > 0
                           ? static_cast<double>(inferred) /
                                 static_cast<double>(out.joint_samples)
                           : 0.0;
  const double inv_sqrt6 = 1.0 / std::sqrt(6.0);
  for (size_t t = 1; t + 1 < frames.size(); ++t) {
    const BodyFrame& a = frames[t - 1];
    const BodyFrame& b = frames[t];
    const BodyFrame& c = frames[t + 1];
    if (a.bodies.empty() || b.bodies.empty() || c.bodies.empty()) continue;
    if (b.sequence != a.sequence + 1 || c.sequence != b.sequence + 1) continue;
    for (int j = 0; j < kJointCount; ++j) {
      if (!Tracked(a.bodies[0], j) || !Tracked(b.bodies[0], j) ||
          !Tracked(c.bodies[0], j))
        continue;
      const size_t k = static_cast<size_t>(j);
      const Eigen::Vector3d second =
          (c.bodies[0].joints[k].position_in_sensor -
           2.0 * b.bodies[0].joints[k].position_in_sensor +
           a.bodies[0].joints[k].position_in_sensor) *
          inv_sqrt6;
      auto& bucket = d[static_cast<size_t>(ClassOf(JointAt(j)))];
      for (int axis = 0; axis < 3; ++axis) bucket.push_back(second[axis]);
    }
  }
  for (size_t c = 0; c < 3; ++c) {
    TrackerStatistics::ClassJitter& cj = out.jitter[c];
    cj.samples = static_cast<int64_t>(d[c].size());
    if (d[c].empty()) continue;
    cj.robust_m = RobustSpread(d[c]);
    cj.std_m = StandardDeviation(d[c]);
    int64_t jumps = 0;
    for (double x : d[c]) jumps += std::abs(x) > kTrackerJumpThresholdM;
    cj.jump_share =
        static_cast<double>(jumps) / static_cast<double>(d[c].size());
  }
  std::vector<double> bone_std;
  for (const Bone& bone : Bones()) {
    std::vector<double> lengths;
    for (const BodyFrame& f : frames) {
      if (f.bodies.empty()) continue;
      const Body& body = f.bodies[0];
      if (!Tracked(body, Index(bone.parent)) ||
          !Tracked(body, Index(bone.child)))
        continue;
      lengths.push_back((body.joints[bone.parent].position_in_sensor -
                         body.joints[bone.child].position_in_sensor)
                            .norm());
    }
    if (lengths.size() >= 2) bone_std.push_back(StandardDeviation(lengths));
  }
  out.bones_measured = static_cast<int>(bone_std.size());
  out.bone_length_std_m = Median(std::move(bone_std));
  return out;
}

}  // namespace trimo
