// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "mocap/filters/conventions.hpp"

namespace mocap::filters {

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

/// Hamilton product p ⊗ q of [w, x, y, z] quaternions.
template <class T>
inline Vec4<T> quat_mul(const Vec4<T>& p, const Vec4<T>& q) {
  return Vec4<T>(p(0) * q(0) - p(1) * q(1) - p(2) * q(2) - p(3) * q(3),
                 p(0) * q(1) + p(1) * q(0) + p(2) * q(3) - p(3) * q(2),
                 p(0) * q(2) - p(1) * q(3) + p(2) * q(0) + p(3) * q(1),
                 p(0) * q(3) + p(1) * q(2) - p(2) * q(1) + p(3) * q(0));
}

template <class T>
inline Vec4<T> quat_conj(const Vec4<T>& q) {
  return Vec4<T>(q(0), -q(1), -q(2), -q(3));
}

/// Rotation matrix of a unit quaternion: v_E = C(q) v_S (the paper's eq. 4, S_b^n).
template <class T>
inline Mat3<T> rotation_matrix(const Vec4<T>& q) {
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  Mat3<T> c;
  c << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),  //
      2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),   //
      2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
  return c;
}

/// C(q) v (transposed: C(q)ᵀ v) with C's elements as rotation_matrix forms them, in scalars: a matrix built
/// element by element in memory would make the product's column loads wait for its stores.
template <class T>
inline Vec3<T> rotate_by_matrix_of(const Vec4<T>& q, const Vec3<T>& v, bool transposed) {
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  const T c00 = 1.0 - 2.0 * (y * y + z * z), c01 = 2.0 * (x * y - w * z), c02 = 2.0 * (x * z + w * y);
  const T c10 = 2.0 * (x * y + w * z), c11 = 1.0 - 2.0 * (x * x + z * z), c12 = 2.0 * (y * z - w * x);
  const T c20 = 2.0 * (x * z - w * y), c21 = 2.0 * (y * z + w * x), c22 = 1.0 - 2.0 * (x * x + y * y);
  if (transposed) {
    return Vec3<T>(c00 * v(0) + c10 * v(1) + c20 * v(2), c01 * v(0) + c11 * v(1) + c21 * v(2),
                   c02 * v(0) + c12 * v(1) + c22 * v(2));
  }
  return Vec3<T>(c00 * v(0) + c01 * v(1) + c02 * v(2), c10 * v(0) + c11 * v(1) + c12 * v(2),
                 c20 * v(0) + c21 * v(1) + c22 * v(2));
}

/// v_E = q ⊗ [0, v_S] ⊗ q*, for a unit quaternion: C(q) v.
template <class T>
inline Vec3<T> rotate(const Vec4<T>& q, const Vec3<T>& v) {
  return rotate_by_matrix_of(q, v, false);
}

/// v_S = q* ⊗ [0, v_E] ⊗ q, for a unit quaternion: C(q)ᵀ v.
template <class T>
inline Vec3<T> rotate_inverse(const Vec4<T>& q, const Vec3<T>& v) {
  return rotate_by_matrix_of(q, v, true);
}

/// v / ‖v‖ with one division: Eigen's normalized() divides every element, and divisions are slow.
template <class Derived>
inline typename Derived::PlainObject normalised(const Eigen::MatrixBase<Derived>& v) {
  return (1.0 / v.norm()) * v;
}

/// 1/√x for x near 1 (the squared norm of a unit quaternion after a small correction): within 1e-4 of 1 by
/// the series 1 − e/2 + 3e²/8 − 5e³/16 in e = x − 1, whose next term is below 3e-17, so exact to double
/// precision, and with no square root and division, whose latency lies on the attitude's path from one
/// sample to the next; elsewhere 1/√x.
inline double inverse_sqrt_near_one(double x) {
  const double e = x - 1.0;
  if (std::abs(e) < 1e-4) return (1.0 - 0.5 * e) + (e * e) * (0.375 - 0.3125 * e);
  return 1.0 / std::sqrt(x);
}

/// Quaternion of a rotation by |rotvec| radians about rotvec's direction (the exponential map).
Quat quat_from_rotation_vector(const Eigen::Vector3d& rotvec);

/// Rotation by `yaw_rad` about +z (up in ENU, down in NED).
inline Quat yaw_rotation(double yaw_rad) {
  return quat_from_rotation_vector(Eigen::Vector3d(0.0, 0.0, yaw_rad));
}

/// Rotation vector (axis · angle, angle in [0, π]) of a unit quaternion: the logarithm map.
Eigen::Vector3d rotation_vector(const Quat& q);

/// Unit quaternion with w ≥ 0, so that q and −q (the same rotation) compare equal.
Quat canonical(const Quat& q);

/// Angle in radians of the rotation between two unit quaternions, sign-invariant.
double angle_between(const Quat& a, const Quat& b);

/// The one place where Eigen's (x, y, z, w) coefficient order meets ours.
inline Eigen::Quaterniond to_eigen(const Quat& q) { return Eigen::Quaterniond(q(0), q(1), q(2), q(3)); }
inline Quat from_eigen(const Eigen::Quaterniond& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }

}  // namespace mocap::filters
