#include "trimo/fusion/body_tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <numeric>

namespace trimo {

void JointFilter::Predict(double dt, const JointFilterOptions& o) {
  if (dt <= 0) return;
  // x' = F x, P' = F P F^T + Q for white acceleration noise.
  x_.head<3>() += dt * x_.tail<3>();
  const double q = o.acceleration_sigma * o.acceleration_sigma;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
  f.topRightCorner<3, 3>().diagonal().setConstant(dt);
  p_ = f * p_ * f.transpose();
  p_.topLeftCorner<3, 3>().diagonal().array() += q * dt4 / 4;
  p_.topRightCorner<3, 3>().diagonal().array() += q * dt3 / 2;
  p_.bottomLeftCorner<3, 3>().diagonal().array() += q * dt3 / 2;
  p_.bottomRightCorner<3, 3>().diagonal().array() += q * dt2;
}

bool JointFilter::Update(double t_s, const Eigen::Vector3d& z,
                         const Eigen::Matrix3d& r,
                         const JointFilterOptions& o) {
  if (!initialized_ || t_s - t_ > o.max_gap_s) {
    initialized_ = true;
    t_ = t_s;
    x_.head<3>() = z;
    x_.tail<3>().setZero();
    p_.setZero();
    p_.topLeftCorner<3, 3>() = r;
    p_.bottomRightCorner<3, 3>() =
        Eigen::Matrix3d::Identity() * 1.0;  // (1 m/s)^2
    rejected_in_a_row_ = 0;
    return true;
  }
  // A view older than the state (it arrived late) is applied at the state
  // time: its age is at most a frame period.
  Predict(t_s - t_, o);
  t_ = std::max(t_, t_s);
  const Eigen::Vector3d innovation = z - x_.head<3>();
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  if (llt.info() != Eigen::Success) return false;
  const double d2 = innovation.dot(llt.solve(innovation));
  if (d2 > o.gate_chi2) {
    if (++rejected_in_a_row_ >= o.restart_after_rejections) {
      initialized_ = false;
      return Update(t_s, z, r, o);
    }
    return false;
  }
  rejected_in_a_row_ = 0;
  // K = P H^T S^-1 with H = [I 0].
  const Eigen::Matrix<double, 6, 3> k =
      (llt.solve(p_.topRows<3>())).transpose();
  x_ += k * innovation;
  p_ -= k * p_.topRows<3>();
  p_ = 0.5 * (p_ + p_.transpose());
  return true;
}

Eigen::Vector3d JointFilter::PositionAt(double t_s) const {
  return x_.head<3>() + std::max(0.0, t_s - t_) * x_.tail<3>();
}

Eigen::Matrix3d JointFilter::PositionCovarianceAt(
    double t_s, const JointFilterOptions& o) const {
  JointFilter copy = *this;
  copy.Predict(t_s - t_, o);
  return copy.p_.topLeftCorner<3, 3>();
}

void BodyTracker::ViewOffsets::Reset(uint32_t id) {
  sensor_id = id;
  used = true;
  for (int j = 0; j < kJointCount; ++j) {
    offset[j].setZero();
    count[j] = 0;
    t_s[j] = 0;
    state[j] = TrackingState::kNotTracked;
    weight[j] = 0;
  }
}

BodyTracker::ViewOffsets* BodyTracker::OffsetsFor(uint32_t sensor_id) {
  ViewOffsets* free_slot = nullptr;
  for (ViewOffsets& o : offsets_) {
    if (o.used && o.sensor_id == sensor_id) return &o;
    if (!o.used && free_slot == nullptr) free_slot = &o;
  }
  if (free_slot != nullptr) free_slot->Reset(sensor_id);
  return free_slot;
}

void BodyTracker::Update(std::span<const BodyView> views) {
  const size_t n = std::min<size_t>(views.size(), kMaxViews);
  if (n == 0) return;
  std::optional<JointPositions> reference;
  if (initialized_) {
    double t = 0;
    Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      t += views[i].t_s / static_cast<double>(n);
      pelvis += views[i].world_from_sensor *
                views[i]
                    .body->joints[Index(JointType::kSpineBase)]
                    .position_in_sensor /
                static_cast<double>(n);
    }
    reference = PoseAt(t);
    // The person is not where the filters expect (a lost track, or a
    // different person under the same id): start again from these views.
    if ((pelvis - (*reference)[Index(JointType::kSpineBase)]).norm() >
        filter_.reset_distance_m) {
      reference.reset();
      joints_ = {};
      for (ViewOffsets& o : offsets_) o.used = false;
    }
  }
  const auto swapped =
      DetectSwappedViews(views.first(n), reference ? &*reference : nullptr);
  std::array<size_t, kMaxViews> order;
  std::iota(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n),
            size_t{0});
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n),
            [&](size_t a, size_t b) { return views[a].t_s < views[b].t_s; });
  std::array<ViewOffsets*, kMaxViews> view_offsets{};
  for (size_t i = 0; i < n; ++i)
    view_offsets[i] = OffsetsFor(views[i].sensor_id);
  for (size_t k = 0; k < n; ++k) {
    const BodyView& v = views[order[k]];
    for (int j = 0; j < kJointCount; ++j) {
      const JointType source =
          swapped[order[k]] ? MirrorJoint(JointAt(j)) : JointAt(j);
      const JointObservation& o =
          v.body->joints[static_cast<size_t>(Index(source))];
      if (o.state == TrackingState::kNotTracked) continue;
      if (o.state == TrackingState::kInferred && !fusion_.use_inferred)
        continue;
      const JointView jv{v.world_from_sensor * o.position_in_sensor,
                         v.world_from_sensor.translation, o.state};
      if (!jv.point_in_world.allFinite()) continue;
      const ViewModel m = ModelView(JointAt(j), jv, fusion_);
      JointFilter& filter = joints_[static_cast<size_t>(j)];
      ViewOffsets* learned = filter_.view_offset_time_constant_s > 0
                                 ? view_offsets[order[k]]
                                 : nullptr;
      Eigen::Vector3d point = m.point;
      if (learned != nullptr) {
        const size_t jj = static_cast<size_t>(j);
        Eigen::Vector3d& offset = learned->offset[jj];
        // An Inferred joint is a guess with its own offset, held while it
        // lasts: a change of state starts the offset again.
        if (o.state != learned->state[jj]) {
          learned->state[jj] = o.state;
          learned->count[jj] = 0;
          offset.setZero();
        }
        if (filter.initialized()) {
          // The running mean of the residuals at first, then an
          // exponential one over the time constant.
          const double dt = std::max(0.0, v.t_s - learned->t_s[jj]);
          const double gain =
              std::max(1.0 / (learned->count[jj] + 1),
                       std::min(1.0, dt / filter_.view_offset_time_constant_s));
          offset += gain * (m.point - filter.PositionAt(v.t_s) - offset);
          ++learned->count[jj];
          learned->t_s[jj] = v.t_s;
          learned->weight[jj] = m.information.trace();
        }
        point -= offset;
      }
      filter.Update(v.t_s, point, m.information.inverse(), filter_);
    }
  }
  // Keep each joint's offsets centred over this batch's views: what the
  // views agree on stays where they put it.
  if (filter_.view_offset_time_constant_s > 0) {
    for (size_t j = 0; j < kJointCount; ++j) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      double total = 0;
      int used = 0;
      for (size_t i = 0; i < n; ++i) {
        if (view_offsets[i] == nullptr || view_offsets[i]->count[j] == 0)
          continue;
        mean += view_offsets[i]->weight[j] * view_offsets[i]->offset[j];
        total += view_offsets[i]->weight[j];
        ++used;
      }
      if (used < 2 || !(total > 0)) continue;
      mean /= total;
      for (size_t i = 0; i < n; ++i) {
        if (view_offsets[i] == nullptr || view_offsets[i]->count[j] == 0)
          continue;
        view_offsets[i]->offset[j] -= mean;
      }
    }
  }
  initialized_ = true;
}

std::optional<JointPositions> BodyTracker::PoseAt(double t_s) const {
  if (!initialized_) return std::nullopt;
  JointPositions p;
  for (int j = 0; j < kJointCount; ++j)
    p[static_cast<size_t>(j)] = joints_[static_cast<size_t>(j)].PositionAt(t_s);
  return p;
}

}  // namespace trimo
