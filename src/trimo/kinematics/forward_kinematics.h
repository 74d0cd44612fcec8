#pragma once

// The body model's forward kinematics, templated on the scalar so that the
// inverse kinematics differentiates the same code (Ceres's Jets). Each
// chain takes the coordinates it depends on as separate arrays, in the
// order of the Coordinate enum, as the solver's parameter blocks hold them.

#include <Eigen/Core>
#include <cmath>

#include "trimo/kinematics/body_model.h"

namespace trimo::fk {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
Mat3<T> RotX(const T& a) {
  using std::cos, std::sin;
  Mat3<T> r;
  r << T(1), T(0), T(0), T(0), cos(a), -sin(a), T(0), sin(a), cos(a);
  return r;
}
template <typename T>
Mat3<T> RotY(const T& a) {
  using std::cos, std::sin;
  Mat3<T> r;
  r << cos(a), T(0), sin(a), T(0), T(1), T(0), -sin(a), T(0), cos(a);
  return r;
}
template <typename T>
Mat3<T> RotZ(const T& a) {
  using std::cos, std::sin;
  Mat3<T> r;
  r << cos(a), -sin(a), T(0), sin(a), cos(a), T(0), T(0), T(0), T(1);
  return r;
}

template <typename T>
Vec3<T> Cast(const Eigen::Vector3d& v) {
  return v.cast<T>();
}

// The pelvis: `rot` = tilt, list, rotation; `pos` = tx, ty, tz.
template <typename T>
struct Frame {
  Mat3<T> r;
  Vec3<T> p;
  Vec3<T> Apply(const Vec3<T>& local) const { return p + r * local; }
};

template <typename T>
Frame<T> Pelvis(const T* rot, const T* pos) {
  return {RotY(rot[2]) * RotZ(rot[0]) * RotX(rot[1]),
          Vec3<T>(pos[0], pos[1], pos[2])};
}

// The torso, at SpineBase: `lumbar` = extension, bending, rotation.
template <typename T>
Frame<T> Torso(const BodyDimensions& b, const Frame<T>& pelvis,
               const T* lumbar) {
  return {pelvis.r * RotZ(lumbar[0]) * RotX(lumbar[1]) * RotY(lumbar[2]),
          pelvis.Apply(Cast<T>(b.spine_base))};
}

// The head, at Neck: `neck` = flexion, bending.
template <typename T>
Frame<T> Head(const BodyDimensions& b, const Frame<T>& torso, const T* neck) {
  return {torso.r * RotZ(neck[0]) * RotX(neck[1]),
          torso.Apply(Cast<T>(b.neck))};
}

// +1 on the right, -1 on the left: the lateral offsets and the adduction
// and rotation axes turn with it.
template <typename T>
Vec3<T> Mirrored(const Eigen::Vector3d& right, double side) {
  return Vec3<T>(T(right.x()), T(right.y()), T(right.z() * side));
}

// The upper arm at the shoulder centre: `shoulder` = flexion, adduction,
// rotation.
template <typename T>
Frame<T> UpperArm(const BodyDimensions& b, const Frame<T>& torso,
                  const T* shoulder, double side) {
  return {torso.r * RotZ(shoulder[0]) * RotX(shoulder[1] * T(side)) *
              RotY(shoulder[2] * T(side)),
          torso.Apply(Mirrored<T>(b.shoulder_right, side))};
}
template <typename T>
Frame<T> Forearm(const BodyDimensions& b, const Frame<T>& upper_arm,
                 const T* elbow) {
  return {upper_arm.r * RotZ(elbow[0]),
          upper_arm.Apply(Vec3<T>(T(0), T(-b.upper_arm), T(0)))};
}
template <typename T>
Vec3<T> Wrist(const BodyDimensions& b, const Frame<T>& forearm) {
  return forearm.Apply(Vec3<T>(T(0), T(-b.forearm), T(0)));
}

// The thigh at the hip centre: `hip` = flexion, adduction, rotation.
template <typename T>
Frame<T> Thigh(const BodyDimensions& b, const Frame<T>& pelvis, const T* hip,
               double side) {
  return {
      pelvis.r * RotZ(hip[0]) * RotX(hip[1] * T(side)) * RotY(hip[2] * T(side)),
      pelvis.Apply(Vec3<T>(T(0), T(0), T(b.hip_half_width * side)))};
}
// The shank at the knee; knee flexion folds it backward.
template <typename T>
Frame<T> Shank(const BodyDimensions& b, const Frame<T>& thigh, const T* knee) {
  return {thigh.r * RotZ(-knee[0]),
          thigh.Apply(Vec3<T>(T(0), T(-b.thigh), T(0)))};
}
// The foot at the ankle; dorsiflexion lifts the toes.
template <typename T>
Frame<T> Foot(const BodyDimensions& b, const Frame<T>& shank, const T* ankle) {
  return {shank.r * RotZ(ankle[0]),
          shank.Apply(Vec3<T>(T(0), T(-b.shank), T(0)))};
}
template <typename T>
Vec3<T> FootJoint(const BodyDimensions& b, const Frame<T>& foot) {
  return foot.Apply(Vec3<T>(T(b.foot.x()), T(b.foot.y()), T(0)));
}

}  // namespace trimo::fk
