#include "trimo/formats/ground_truth.h"

#include <algorithm>

#include "trimo/protocol/convert.h"
#include "trimo/util/time.h"

namespace trimo {

std::vector<JointPositions> GroundTruthTrack::At(double t_s) const {
  std::vector<JointPositions> out;
  if (frames_.empty()) return out;
  const int64_t t = SecondsToNanos(t_s);
  auto it = std::lower_bound(frames_.begin(), frames_.end(), t,
                             [](const wire::GroundTruthFrame& g, int64_t x) {
                               return g.t_true_ns() < x;
                             });
  if (it == frames_.end()) it = frames_.end() - 1;
  const wire::GroundTruthFrame& b = *it;
  const wire::GroundTruthFrame& a = it == frames_.begin() ? b : *(it - 1);
  const double span = static_cast<double>(b.t_true_ns() - a.t_true_ns());
  const double u =
      span > 0
          ? std::clamp(static_cast<double>(t - a.t_true_ns()) / span, 0.0, 1.0)
          : 0.0;
  for (const wire::PersonTruth& pb : b.people()) {
    const wire::PersonTruth* pa = nullptr;
    for (const wire::PersonTruth& q : a.people()) {
      if (q.person_id() == pb.person_id()) pa = &q;
    }
    if (pb.joints_size() != kJointCount) continue;
    JointPositions p;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d jb = ToEigen(pb.joints(j));
      const Eigen::Vector3d ja =
          pa && pa->joints_size() == kJointCount ? ToEigen(pa->joints(j)) : jb;
      p[j] = (1 - u) * ja + u * jb;
    }
    out.push_back(p);
  }
  return out;
}

const JointPositions* NearestByPelvis(const std::vector<JointPositions>& people,
                                      const Eigen::Vector3d& pelvis) {
  const JointPositions* best = nullptr;
  for (const JointPositions& p : people) {
    if (!best || (p[0] - pelvis).norm() < ((*best)[0] - pelvis).norm())
      best = &p;
  }
  return best;
}

}  // namespace trimo
