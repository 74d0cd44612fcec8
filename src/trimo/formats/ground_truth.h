#pragma once

#include <vector>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/skeleton/motion_clip.h"

namespace trimo {

// A recording's ground truth (the simulator's people), to score what was
// fused against: every person's true joints at any time, linear between
// the recorded samples. Frames are added in time order.
class GroundTruthTrack {
 public:
  void Add(const wire::GroundTruthFrame& g) { frames_.push_back(g); }
  bool empty() const { return frames_.empty(); }
  // Every true person at `t_s` (the recording's clock: true time, which is
  // server time in simulated and fused recordings).
  std::vector<JointPositions> At(double t_s) const;

 private:
  std::vector<wire::GroundTruthFrame> frames_;
};

// Of `people` (true joints at one instant), the one whose pelvis
// (SpineBase) is nearest `pelvis`; null if there is none.
const JointPositions* NearestByPelvis(const std::vector<JointPositions>& people,
                                      const Eigen::Vector3d& pelvis);

}  // namespace trimo
