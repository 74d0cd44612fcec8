#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>

#include "trimo/fusion/body_fusion.h"
#include "trimo/fusion/fuser.h"

namespace trimo {

// Constant-velocity Kalman filter of one joint's position, fed one view at
// a time at that view's own capture time (sensors are not triggered
// together, so views of one "frame" are up to a frame period apart).
struct JointFilterOptions {
  // Process noise: white acceleration, m/s^2 (a walking wrist reaches
  // 20-30 m/s^2 at the ends of its swing).
  double acceleration_sigma = 25.0;
  // Innovations beyond this squared Mahalanobis distance (3 dof: 99.9 %)
  // are rejected as outliers...
  double gate_chi2 = 16.27;
  // ... unless that many in a row were: then the filter restarts there.
  int restart_after_rejections = 6;
  // A joint not updated for this long restarts from its next view.
  double max_gap_s = 0.5;
  // A body whose pelvis is this far from where the filters predict it
  // restarts all its filters.
  double reset_distance_m = 0.5;
  // Each view's own offset per joint (a body tracker's error is mostly a
  // slowly varying offset per viewpoint, not white noise) is learned as
  // the mean of its residuals against the filter over about this long, and
  // taken off the view before the update; offsets are kept centred over
  // the views of each batch (weighted by each view's information), so the
  // fused position stays the views' information-weighted consensus.
  // 0: no offsets.
  double view_offset_time_constant_s = 3.0;
};

class JointFilter {
 public:
  bool initialized() const { return initialized_; }
  double time_s() const { return t_; }
  // Predicts to `t_s` (if later than the state) and updates with the view
  // z, covariance r. Returns false if the view was gated out.
  bool Update(double t_s, const Eigen::Vector3d& z, const Eigen::Matrix3d& r,
              const JointFilterOptions& options);
  // The position predicted to `t_s`, and its covariance.
  Eigen::Vector3d PositionAt(double t_s) const;
  Eigen::Matrix3d PositionCovarianceAt(double t_s,
                                       const JointFilterOptions& options) const;

 private:
  void Predict(double dt, const JointFilterOptions& options);
  bool initialized_ = false;
  double t_ = 0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
  int rejected_in_a_row_ = 0;
};

// One person followed over time: each new batch of views is un-swapped
// against the filters' predicted pose, every joint of every view is
// modelled as in FuseJoint (bias removed, ray-aligned covariance) and fed
// to that joint's filter in capture-time order. The pose can be asked for
// at any time: at the newest view's time it adds no latency; later it is
// a constant-velocity prediction.
// Threading: not thread-safe; one per person.
class BodyTracker {
 public:
  BodyTracker(FusionOptions fusion = {}, JointFilterOptions filter = {})
      : fusion_(fusion), filter_(filter) {}

  void Update(std::span<const BodyView> views);
  bool initialized() const { return initialized_; }
  // Joint positions predicted to `t_s`; nothing before the first update.
  std::optional<JointPositions> PoseAt(double t_s) const;

 private:
  // One sensor's learned offsets (fixed size: no allocation per frame).
  struct ViewOffsets {
    uint32_t sensor_id = 0;
    bool used = false;
    Eigen::Vector3d offset[kJointCount];
    int count[kJointCount];            // residuals averaged so far
    double t_s[kJointCount];           // newest residual's time
    TrackingState state[kJointCount];  // of the newest view
    double weight[kJointCount];        // its information's trace
    void Reset(uint32_t id);           // empty, for sensor `id`
  };
  ViewOffsets* OffsetsFor(uint32_t sensor_id);

  FusionOptions fusion_;
  JointFilterOptions filter_;
  std::array<JointFilter, kJointCount> joints_;
  std::array<ViewOffsets, kMaxViews> offsets_;
  bool initialized_ = false;
};

}  // namespace trimo
