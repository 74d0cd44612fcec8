#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "trimo/kinematics/inverse_kinematics.h"

namespace trimo {

// Joint angles of every person as they are fused, frame by frame: a
// person's first `scale_frames` frames that show the trunk and both legs
// scale the body model to them (no angles until then), and every frame
// after is solved from their previous one. A person not updated for
// `forget_after_frames` updates of others is forgotten, and is scaled
// again if they come back.
class LiveKinematics {
 public:
  struct Options {
    int scale_frames = 60;  // 2 s at 30 Hz
    int forget_after_frames = 150;
    InverseKinematicsOptions ik;
    Status Check() const;
  };
  explicit LiveKinematics(const Options& options);
  ~LiveKinematics();

  // The person's coordinates now, once their body is scaled (and the
  // frame has the joints to solve it).
  std::optional<Coordinates> Update(uint64_t person_id,
                                    const SkeletonSample& frame);
  // Call once per fused instant, after its people: counts the instants a
  // person has been missing.
  void EndInstant();
  size_t people() const { return people_.size(); }

 private:
  struct Person {
    std::vector<SkeletonSample> scaling;
    std::unique_ptr<InverseKinematics> ik;
    int missing = 0;
    bool seen = false;
  };
  Options options_;
  std::map<uint64_t, Person> people_;
};

}  // namespace trimo
