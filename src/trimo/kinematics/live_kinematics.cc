#include "trimo/kinematics/live_kinematics.h"

namespace trimo {

Status LiveKinematics::Options::Check() const {
  if (scale_frames < 10)
    return InvalidArgumentError("scale_frames must be at least 10");
  if (forget_after_frames < 1)
    return InvalidArgumentError("forget_after_frames must be at least 1");
  return ik.Check();
}

LiveKinematics::LiveKinematics(const Options& options) : options_(options) {}
LiveKinematics::~LiveKinematics() = default;

std::optional<Coordinates> LiveKinematics::Update(uint64_t person_id,
                                                  const SkeletonSample& frame) {
  Person& p = people_[person_id];
  p.seen = true;
  if (!p.ik) {
    p.scaling.push_back(frame);
    if (static_cast<int>(p.scaling.size()) < options_.scale_frames)
      return std::nullopt;
    auto body = ScaleBody(p.scaling);
    if (!body.ok()) {
      // Not yet enough of the body in view: keep the newest frames.
      p.scaling.erase(p.scaling.begin(),
                      p.scaling.begin() + options_.scale_frames / 2);
      return std::nullopt;
    }
    p.scaling.clear();
    p.ik = std::make_unique<InverseKinematics>(*body, options_.ik);
  }
  const auto solved = p.ik->Solve(frame);
  if (!solved) return std::nullopt;
  return solved->q;
}

void LiveKinematics::EndInstant() {
  for (auto it = people_.begin(); it != people_.end();) {
    Person& p = it->second;
    p.missing = p.seen ? 0 : p.missing + 1;
    p.seen = false;
    if (p.missing > options_.forget_after_frames) {
      it = people_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace trimo
