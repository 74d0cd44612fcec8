#include "trimo/kinematics/inverse_kinematics.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "trimo/kinematics/forward_kinematics.h"

namespace trimo {
namespace {

using J = JointType;
using C = Coordinate;

// Where a modelled joint should go and how much it counts (1/sigma; 0 for
// a joint missing from the frame). The cost functions read it, so one
// Ceres problem serves every frame.
struct Target {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double weight = 0;
};

template <typename T>
bool Residual(const fk::Vec3<T>& model, const Target& target, T* residual) {
  for (int i = 0; i < 3; ++i)
    residual[i] = (model[i] - T(target.position[i])) * T(target.weight);
  return true;
}

// A joint on the pelvis: SpineBase or a hip centre (side 0: SpineBase).
struct PelvisCost {
  const BodyDimensions* body;
  const Target* target;
  double side;
  template <typename T>
  bool operator()(const T* rot, const T* pos, T* residual) const {
    const auto pelvis = fk::Pelvis(rot, pos);
    const fk::Vec3<T> local =
        side == 0 ? fk::Cast<T>(body->spine_base)
                  : fk::Vec3<T>(T(0), T(0), T(body->hip_half_width * side));
    return Residual(pelvis.Apply(local), *target, residual);
  }
};

// A joint on the torso (SpineMid, SpineShoulder, Neck), or the head.
struct TorsoCost {
  const BodyDimensions* body;
  const Target* target;
  Eigen::Vector3d local;
  template <typename T>
  bool operator()(const T* rot, const T* pos, const T* lumbar,
                  T* residual) const {
    const auto torso = fk::Torso(*body, fk::Pelvis(rot, pos), lumbar);
    return Residual(torso.Apply(fk::Cast<T>(local)), *target, residual);
  }
};
struct HeadCost {
  const BodyDimensions* body;
  const Target* target;
  template <typename T>
  bool operator()(const T* rot, const T* pos, const T* lumbar, const T* neck,
                  T* residual) const {
    const auto torso = fk::Torso(*body, fk::Pelvis(rot, pos), lumbar);
    const auto head = fk::Head(*body, torso, neck);
    return Residual(head.Apply(fk::Cast<T>(body->head)), *target, residual);
  }
};

// A joint of an arm: 0 the shoulder centre, 1 the elbow, 2 the wrist.
struct ArmCost {
  const BodyDimensions* body;
  const Target* target;
  double side;
  int depth;
  template <typename T>
  bool operator()(const T* rot, const T* pos, const T* lumbar,
                  const T* shoulder, const T* elbow, T* residual) const {
    const auto torso = fk::Torso(*body, fk::Pelvis(rot, pos), lumbar);
    const auto upper = fk::UpperArm(*body, torso, shoulder, side);
    if (depth == 0) return Residual(upper.p, *target, residual);
    const auto fore = fk::Forearm(*body, upper, elbow);
    if (depth == 1) return Residual(fore.p, *target, residual);
    return Residual(fk::Wrist(*body, fore), *target, residual);
  }
};

// A joint of a leg: 1 the knee, 2 the ankle, 3 the foot.
struct LegCost {
  const BodyDimensions* body;
  const Target* target;
  double side;
  int depth;
  template <typename T>
  bool operator()(const T* rot, const T* pos, const T* hip, const T* knee,
                  const T* ankle, T* residual) const {
    const auto thigh = fk::Thigh(*body, fk::Pelvis(rot, pos), hip, side);
    const auto shank = fk::Shank(*body, thigh, knee);
    if (depth == 1) return Residual(shank.p, *target, residual);
    const auto foot = fk::Foot(*body, shank, ankle);
    if (depth == 2) return Residual(foot.p, *target, residual);
    return Residual(fk::FootJoint(*body, foot), *target, residual);
  }
};

// The priors of one block of N coordinates: each pulled toward 0 with its
// sigma (0: not pulled), and toward its previous value with the continuity
// sigma while there is one.
template <int N>
struct PriorCost {
  std::array<double, N> sigma;
  const double* previous;  // N values
  const bool* has_previous;
  double continuity_sigma;
  template <typename T>
  bool operator()(const T* q, T* residual) const {
    for (int i = 0; i < N; ++i) {
      residual[i] = sigma[i] > 0 ? q[i] / T(sigma[i]) : T(0);
      residual[N + i] = *has_previous && continuity_sigma > 0
                            ? (q[i] - T(previous[i])) / T(continuity_sigma)
                            : T(0);
    }
    return true;
  }
};

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

}  // namespace

Status InverseKinematicsOptions::Check() const {
  if (!(default_sigma_m > 0))
    return InvalidArgumentError("default_sigma_m must be positive");
  if (!(min_sigma_m > 0))
    return InvalidArgumentError("min_sigma_m must be positive");
  if (!(prior_sigma_rad > 0) || !(axial_prior_sigma_rad > 0) ||
      !(lumbar_prior_sigma_rad > 0))
    return InvalidArgumentError("prior sigmas must be positive");
  if (!(continuity_sigma_rad >= 0))
    return InvalidArgumentError("continuity_sigma_rad must be 0 or more");
  if (max_iterations < 1)
    return InvalidArgumentError("max_iterations must be at least 1");
  if (min_joints < 3 || min_joints > 19)
    return InvalidArgumentError("min_joints must be within 3..19");
  return Status::Ok();
}

struct InverseKinematics::Problem {
  BodyDimensions body;
  InverseKinematicsOptions options;
  Coordinates q{};
  Coordinates previous{};
  bool has_previous = false;
  std::array<Target, kJointCount> targets{};
  ceres::Problem problem;

  double* Block(C first) { return q.data() + Index(first); }

  template <int N>
  void AddPrior(C first, std::array<double, N> sigma) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorCost<N>, 2 * N, N>(
            new PriorCost<N>{sigma, previous.data() + Index(first),
                             &has_previous, options.continuity_sigma_rad}),
        nullptr, Block(first));
  }

  Problem(const BodyDimensions& b, const InverseKinematicsOptions& o)
      : body(b), options(o) {
    double* rot = Block(C::kPelvisTilt);
    double* pos = Block(C::kPelvisTx);
    double* lumbar = Block(C::kLumbarExtension);
    auto target = [&](J j) { return &targets[Index(j)]; };
    auto pelvis = [&](J j, double side) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PelvisCost, 3, 3, 3>(
              new PelvisCost{&body, target(j), side}),
          nullptr, rot, pos);
    };
    pelvis(J::kSpineBase, 0);
    pelvis(J::kHipRight, 1);
    pelvis(J::kHipLeft, -1);
    for (const auto& [j, local] :
         {std::pair{J::kSpineMid, body.spine_mid},
          std::pair{J::kSpineShoulder, body.spine_shoulder},
          std::pair{J::kNeck, body.neck}}) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TorsoCost, 3, 3, 3, 3>(
              new TorsoCost{&body, target(j), local}),
          nullptr, rot, pos, lumbar);
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<HeadCost, 3, 3, 3, 3, 2>(
            new HeadCost{&body, target(J::kHead)}),
        nullptr, rot, pos, lumbar, Block(C::kNeckFlexion));
    struct Side {
      double sign;
      C shoulder, elbow, hip, knee, ankle;
      std::array<J, 3> arm;
      std::array<J, 3> leg;
    };
    for (const Side& s :
         {Side{1,
               C::kArmFlexR,
               C::kElbowFlexR,
               C::kHipFlexionR,
               C::kKneeAngleR,
               C::kAnkleAngleR,
               {J::kShoulderRight, J::kElbowRight, J::kWristRight},
               {J::kKneeRight, J::kAnkleRight, J::kFootRight}},
          Side{-1,
               C::kArmFlexL,
               C::kElbowFlexL,
               C::kHipFlexionL,
               C::kKneeAngleL,
               C::kAnkleAngleL,
               {J::kShoulderLeft, J::kElbowLeft, J::kWristLeft},
               {J::kKneeLeft, J::kAnkleLeft, J::kFootLeft}}}) {
      for (int depth = 0; depth < 3; ++depth) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<ArmCost, 3, 3, 3, 3, 3, 1>(
                new ArmCost{&body, target(s.arm[depth]), s.sign, depth}),
            nullptr, rot, pos, lumbar, Block(s.shoulder), Block(s.elbow));
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<LegCost, 3, 3, 3, 3, 1, 1>(
                new LegCost{&body, target(s.leg[depth]), s.sign, depth + 1}),
            nullptr, rot, pos, Block(s.hip), Block(s.knee), Block(s.ankle));
      }
      const double p = options.prior_sigma_rad;
      const double axial = options.axial_prior_sigma_rad;
      AddPrior<3>(s.hip, {p, p, axial});
      AddPrior<1>(s.knee, {p});
      AddPrior<1>(s.ankle, {p});
      AddPrior<3>(s.shoulder, {p, p, axial});
      AddPrior<1>(s.elbow, {p});
    }
    AddPrior<3>(C::kPelvisTilt, {0, 0, 0});
    AddPrior<3>(C::kLumbarExtension,
                {options.lumbar_prior_sigma_rad, options.lumbar_prior_sigma_rad,
                 options.lumbar_prior_sigma_rad});
    AddPrior<2>(C::kNeckFlexion,
                {options.prior_sigma_rad, options.prior_sigma_rad});
    for (int i = 0; i < kCoordinateCount; ++i) {
      const auto range = RangeOf(CoordinateAt(i));
      if (!range) continue;
      // The block holding coordinate i, and i's place in it.
      const std::array<C, 14> starts = {
          C::kPelvisTilt,  C::kPelvisTx,    C::kHipFlexionR,
          C::kKneeAngleR,  C::kAnkleAngleR, C::kHipFlexionL,
          C::kKneeAngleL,  C::kAnkleAngleL, C::kLumbarExtension,
          C::kNeckFlexion, C::kArmFlexR,    C::kElbowFlexR,
          C::kArmFlexL,    C::kElbowFlexL};
      int start = 0;
      for (C c : starts) {
        if (Index(c) <= i) start = std::max(start, Index(c));
      }
      problem.SetParameterLowerBound(q.data() + start, i - start, range->low);
      problem.SetParameterUpperBound(q.data() + start, i - start, range->high);
    }
  }

  // The pelvis from the hips and the trunk, every joint at rest: where a
  // solve starts without a previous frame.
  void Initialise(const SkeletonSample& s) {
    q.fill(0);
    const Eigen::Vector3d left = s[Index(J::kHipLeft)].position;
    const Eigen::Vector3d right = s[Index(J::kHipRight)].position;
    const Eigen::Vector3d mid = 0.5 * (left + right);
    Eigen::Vector3d up = Eigen::Vector3d::UnitY();
    if (s[Index(J::kSpineShoulder)].valid)
      up = s[Index(J::kSpineShoulder)].position - mid;
    Eigen::Vector3d z = (right - left).normalized();
    Eigen::Vector3d y = (up - up.dot(z) * z).normalized();
    if (!z.allFinite() || !y.allFinite()) {
      z = Eigen::Vector3d::UnitZ();
      y = Eigen::Vector3d::UnitY();
    }
    Eigen::Matrix3d r;
    r.col(0) = y.cross(z);
    r.col(1) = y;
    r.col(2) = z;
    // r = Ry(rotation) Rz(tilt) Rx(list).
    const Eigen::Vector3d x = r.col(0);
    const double tilt = std::asin(std::clamp(x.y(), -1.0, 1.0));
    const double rotation = std::atan2(-x.z(), x.x());
    const Eigen::Matrix3d rest = fk::RotZ(-tilt) * fk::RotY(-rotation) * r;
    q[Index(C::kPelvisTilt)] = tilt;
    q[Index(C::kPelvisList)] = std::atan2(rest(2, 1), rest(1, 1));
    q[Index(C::kPelvisRotation)] = rotation;
    q[Index(C::kPelvisTx)] = mid.x();
    q[Index(C::kPelvisTy)] = mid.y();
    q[Index(C::kPelvisTz)] = mid.z();
  }

  // A limb's three rotations and its hinge from the joint centres, given
  // the frame of the segment it hangs from: `upper` and `lower` are the
  // directions of its two segments (world), `hinge_sign` +1 where the
  // hinge folds forward (elbow), -1 backward (knee).
  static std::array<double, 4> LimbAngles(const Eigen::Matrix3d& parent,
                                          const Eigen::Vector3d& upper,
                                          const Eigen::Vector3d& lower,
                                          double side, double hinge_sign,
                                          C first) {
    // upper = parent Rz(f) Rx(side a) (0, -1, 0), whatever the rotation:
    // a = side asin(-d.z) and f from the rest, or the other branch (f + pi,
    // side (pi - asin(-d.z))), which turns the same segment; each with the
    // rotation about the segment that puts the lower one in place. The
    // branch that lies within the ranges (an arm lifted sideways above the
    // shoulder takes the second).
    const Eigen::Vector3d d = parent.transpose() * upper;
    const double phi = std::asin(std::clamp(-d.z(), -1.0, 1.0));
    const double hinge =
        std::atan2(upper.cross(lower).norm(), upper.dot(lower));
    auto solve = [&](double f, double a) {
      // The lower segment in the frame before the rotation about the upper
      // one: Ry(side r) (hinge_sign sin h, -cos h, 0).
      const Eigen::Matrix3d m = parent * fk::RotZ(f) * fk::RotX(side * a);
      const Eigen::Vector3d e = m.transpose() * lower;
      double r = 0;
      if (std::sin(hinge) > 0.2)
        r = side * std::atan2(-hinge_sign * e.z(), hinge_sign * e.x());
      return std::array<double, 4>{f, a, r, hinge};
    };
    auto outside = [&](const std::array<double, 4>& angles) {
      double sum = 0;
      for (int i = 0; i < 3; ++i) {
        const auto r = RangeOf(CoordinateAt(Index(first) + i));
        sum += std::max({0.0, r->low - angles[i], angles[i] - r->high});
      }
      return sum;
    };
    const double f = std::atan2(d.x(), -d.y());
    const auto principal = solve(f, side * phi);
    const auto other = solve(
        std::remainder(f + std::numbers::pi, 2 * std::numbers::pi),
        side * std::remainder(std::numbers::pi - phi, 2 * std::numbers::pi));
    return outside(other) < outside(principal) ? other : principal;
  }

  // Every limb from its joint centres, where they are in the frame; the
  // pelvis and torso as q has them.
  void InitialiseLimbs(const SkeletonSample& s) {
    const double* c = q.data();
    const auto pelvis =
        fk::Pelvis(c + Index(C::kPelvisTilt), c + Index(C::kPelvisTx));
    const auto torso = fk::Torso(body, pelvis, c + Index(C::kLumbarExtension));
    auto valid = [&](std::initializer_list<J> joints) {
      for (J j : joints) {
        if (targets[Index(j)].weight <= 0) return false;
      }
      return true;
    };
    auto p = [&](J j) { return s[Index(j)].position; };
    struct Limb {
      double side;
      J root, middle, end;
      C first, hinge;
      bool arm;
    };
    for (const Limb& l :
         {Limb{1, J::kHipRight, J::kKneeRight, J::kAnkleRight, C::kHipFlexionR,
               C::kKneeAngleR, false},
          Limb{-1, J::kHipLeft, J::kKneeLeft, J::kAnkleLeft, C::kHipFlexionL,
               C::kKneeAngleL, false},
          Limb{1, J::kShoulderRight, J::kElbowRight, J::kWristRight,
               C::kArmFlexR, C::kElbowFlexR, true},
          Limb{-1, J::kShoulderLeft, J::kElbowLeft, J::kWristLeft, C::kArmFlexL,
               C::kElbowFlexL, true}}) {
      if (!valid({l.root, l.middle, l.end})) continue;
      const auto angles =
          LimbAngles(l.arm ? torso.r : pelvis.r, p(l.middle) - p(l.root),
                     p(l.end) - p(l.middle), l.side, l.arm ? 1 : -1, l.first);
      for (int i = 0; i < 3; ++i) q[Index(l.first) + i] = angles[i];
      q[Index(l.hinge)] = angles[3];
    }
    for (int i = 0; i < kCoordinateCount; ++i) {
      const auto range = RangeOf(CoordinateAt(i));
      if (range) q[i] = std::clamp(q[i], range->low, range->high);
    }
  }

  // The blocks of the limbs and the head, which the first stage of a solve
  // from nothing holds still.
  std::vector<double*> LimbBlocks() {
    std::vector<double*> out;
    for (C c :
         {C::kHipFlexionR, C::kKneeAngleR, C::kAnkleAngleR, C::kHipFlexionL,
          C::kKneeAngleL, C::kAnkleAngleL, C::kNeckFlexion, C::kArmFlexR,
          C::kElbowFlexR, C::kArmFlexL, C::kElbowFlexL})
      out.push_back(Block(c));
    return out;
  }

  // Without a previous frame: the pelvis from the hips, then the trunk
  // with the limbs held, then the limbs from their joints, then all.
  int SolveFromNothing(const SkeletonSample& s, int iterations) {
    Initialise(s);
    // The trunk from its own joints only: the limbs' would pull it toward
    // where their rest pose puts them.
    const std::array<Target, kJointCount> all = targets;
    for (J j : {J::kKneeLeft, J::kKneeRight, J::kAnkleLeft, J::kAnkleRight,
                J::kFootLeft, J::kFootRight, J::kElbowLeft, J::kElbowRight,
                J::kWristLeft, J::kWristRight, J::kHead})
      targets[Index(j)].weight = 0;
    for (double* b : LimbBlocks()) problem.SetParameterBlockConstant(b);
    int n = Run(iterations);
    for (double* b : LimbBlocks()) problem.SetParameterBlockVariable(b);
    targets = all;
    InitialiseLimbs(s);
    return n + Run(2 * iterations);
  }

  double RmsResidual(int* used) const {
    const auto model = ModelJoints(body, q);
    double sum = 0;
    int n = 0;
    for (JointType j : ModelledJoints()) {
      if (targets[Index(j)].weight <= 0) continue;
      sum += (*model[Index(j)] - targets[Index(j)].position).squaredNorm();
      ++n;
    }
    *used = n;
    return n ? std::sqrt(sum / n) : 0;
  }

  int Run(int iterations) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.function_tolerance = 1e-7;
    so.parameter_tolerance = 1e-7;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    return static_cast<int>(summary.iterations.size());
  }
};

InverseKinematics::InverseKinematics(const BodyDimensions& body,
                                     const InverseKinematicsOptions& options)
    : problem_(std::make_unique<Problem>(body, options)) {}
InverseKinematics::~InverseKinematics() = default;

const BodyDimensions& InverseKinematics::body() const { return problem_->body; }

void InverseKinematics::Reset() { problem_->has_previous = false; }

std::optional<PoseSolution> InverseKinematics::Solve(
    const SkeletonSample& frame) {
  Problem& p = *problem_;
  const InverseKinematicsOptions& o = p.options;
  int present = 0;
  for (JointType j : ModelledJoints()) {
    const JointSample& s = frame[Index(j)];
    Target& t = p.targets[Index(j)];
    if (!s.valid || !s.position.allFinite()) {
      t.weight = 0;
      continue;
    }
    const double sigma =
        std::max(o.min_sigma_m, s.sigma_m > 0 ? s.sigma_m : o.default_sigma_m);
    t.position = s.position;
    t.weight = 1 / sigma;
    ++present;
  }
  const bool pelvis = p.targets[Index(J::kSpineBase)].weight > 0 &&
                      p.targets[Index(J::kHipLeft)].weight > 0 &&
                      p.targets[Index(J::kHipRight)].weight > 0;
  if (!pelvis || present < o.min_joints) {
    p.has_previous = false;
    return std::nullopt;
  }
  PoseSolution out;
  if (p.has_previous) {
    out.iterations = p.Run(o.max_iterations);
  } else {
    out.iterations = p.SolveFromNothing(frame, o.max_iterations);
  }
  p.q[Index(C::kPelvisRotation)] = WrapAngle(p.q[Index(C::kPelvisRotation)]);
  out.rms_residual_m = p.RmsResidual(&out.joints_used);
  out.q = p.q;
  p.previous = p.q;
  p.has_previous = true;
  return out;
}

StatusOr<CoordinateTrack> SolveTrack(std::span<const double> t_s,
                                     std::span<const SkeletonSample> frames,
                                     const InverseKinematicsOptions& options) {
  TRIMO_RETURN_IF_ERROR(options.Check());
  if (t_s.size() != frames.size())
    return InvalidArgumentError("SolveTrack: times and frames differ in count");
  TRIMO_ASSIGN_OR_RETURN(const BodyDimensions body, ScaleBody(frames));
  CoordinateTrack track;
  track.body = body;
  InverseKinematics ik(body, options);
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto solution = ik.Solve(frames[i]);
    if (!solution) continue;
    track.t_s.push_back(t_s[i]);
    track.q.push_back(solution->q);
    track.rms_residual_m.push_back(solution->rms_residual_m);
  }
  if (track.q.empty())
    return InvalidArgumentError(
        "no frame has the pelvis and enough joints for the body model");
  return track;
}

double DisplayValue(Coordinate c, double value) {
  return IsTranslation(c) ? value : value * 180 / std::numbers::pi;
}

}  // namespace trimo
