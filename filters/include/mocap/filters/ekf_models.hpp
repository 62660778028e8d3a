// SPDX-License-Identifier: MIT
// Process and measurement models of the quaternion EKFs, as templates so that the tests can
// differentiate them with Eigen::AutoDiffScalar and compare against the hand-written Jacobians.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

/// Earth-frame vector v_E seen in the sensor frame, C(q)ᵀ v_E, written in the homogeneous quadratic
/// form (q0² − q1² − q2² + q3² on the diagonal, as the paper prints h₁) so that its Jacobian is also
/// right off the unit sphere, where the EKF's additive update leaves q. With v_E = up this is h₁
/// (eq. 14), with v_E = m_E it is h₂ (eq. 22).
template <class T>
inline Vec3<T> h_vector(const Vec4<T>& q, const Vec3<T>& v) {
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  return Vec3<T>(
      (w * w + x * x - y * y - z * z) * v(0) + 2.0 * (x * y + w * z) * v(1) + 2.0 * (x * z - w * y) * v(2),
      2.0 * (x * y - w * z) * v(0) + (w * w - x * x + y * y - z * z) * v(1) + 2.0 * (y * z + w * x) * v(2),
      2.0 * (x * z + w * y) * v(0) + 2.0 * (y * z - w * x) * v(1) + (w * w - x * x - y * y + z * z) * v(2));
}

/// ∂h_vector/∂q (3×4): H₁ for v = up, H₂ for v = m_E. h_vector is homogeneous of degree 2, so
/// h_vector(q, v) = ½ H(q, v) q, which the tests also check.
inline Eigen::Matrix<double, 3, 4> h_vector_jacobian(const Quat& q, const Eigen::Vector3d& v) {
  const double w = q(0), x = q(1), y = q(2), z = q(3);
  const double a = v(0), b = v(1), c = v(2);
  Eigen::Matrix<double, 3, 4> h;
  h << w * a + z * b - y * c, x * a + y * b + z * c, -y * a + x * b - w * c, -z * a + w * b + x * c,  //
      -z * a + w * b + x * c, y * a - x * b + w * c, x * a + y * b + z * c, -w * a - z * b + y * c,   //
      y * a - x * b + w * c, z * a - w * b - x * c, w * a + z * b - y * c, x * a + y * b + z * c;
  return 2.0 * h;
}

/// Ω(ω) with q ⊗ [0, ω] = Ω(ω) q, for a body rate ω in the sensor frame (eq. 13).
template <class T>
inline Eigen::Matrix<T, 4, 4> omega_matrix(const Vec3<T>& w) {
  Eigen::Matrix<T, 4, 4> m;
  m << T(0), -w(0), -w(1), -w(2),  //
      w(0), T(0), w(2), -w(1),     //
      w(1), -w(2), T(0), w(0),     //
      w(2), w(1), -w(0), T(0);
  return m;
}

/// Ξ(q) with q ⊗ [0, ω] = Ξ(q) ω: how gyro noise enters the quaternion (Q of eq. 15).
template <class T>
inline Eigen::Matrix<T, 4, 3> xi_matrix(const Vec4<T>& q) {
  Eigen::Matrix<T, 4, 3> m;
  m << -q(1), -q(2), -q(3),  //
      q(0), -q(3), q(2),     //
      q(3), q(0), -q(1),     //
      -q(2), q(1), q(0);
  return m;
}

/// First-order transition A = I + (dt/2) Ω(ω) of eq. 13: q⁻ = A q. Its Jacobian with respect to ω,
/// (dt/2) Ξ(q), is what carries the gyro noise into Q.
template <class T>
inline Eigen::Matrix<T, 4, 4> transition(const Vec3<T>& w, double dt) {
  return Eigen::Matrix<T, 4, 4>::Identity() + (0.5 * dt) * omega_matrix(w);
}

/// The 4-state predict of eqs. 13 and 15: q⁻ = normalize(A q), P⁻ = A P Aᵀ + σ_ω² G Gᵀ with G = (dt/2) Ξ(q)
/// = ∂(A q)/∂ω, which carries the gyro noise into Q.
inline void predict_quaternion(Quat& q, Eigen::Matrix4d& P, const Eigen::Vector3d& gyr_S, double dt,
                               double gyro_noise) {
  const Eigen::Matrix4d a = transition(gyr_S, dt);
  const Eigen::Matrix<double, 4, 3> g = (0.5 * dt) * xi_matrix(q);
  P = a * P * a.transpose() + (gyro_noise * gyro_noise) * g * g.transpose();
  q = (a * q).normalized();
}

/// Exact transition exp((dt/2) Ω(ω)) = cos(θ/2) I + sin(θ/2)/‖ω‖ Ω(ω), θ = ‖ω‖ dt: the rotation by
/// ω·dt without eq. 13's first-order error, which grows with the rate (≈ θ³/48 per step). The result is
/// orthogonal: it keeps ‖q‖ up to rounding.
inline Eigen::Matrix4d transition_exact(const Eigen::Vector3d& w, double dt) {
  const double x2 = 0.25 * dt * dt * w.squaredNorm();  // (θ/2)²
  double c = 0.0;                                      // cos(θ/2)
  double k = 0.0;                                      // sin(θ/2)/‖ω‖
  if (x2 < 1e-2) {
    // Below θ/2 = 0.1 rad (5.7° per sample, nearly every sample of human motion) the Taylor series to the
    // x¹⁰ term are exact to double precision, and cost no square root, sine or cosine.
    // The coefficients are constants (x2 times 1/n!, not x2 / n!, which would divide on every sample), and
    // the powers of x2 are grouped in pairs (Estrin's scheme): the chain from the bias to A is half as long
    // as Horner's.
    const double x4 = x2 * x2;
    c = (1.0 - 0.5 * x2) + x4 * ((1.0 / 24 - x2 * (1.0 / 720)) + x4 * (1.0 / 40320 - x2 * (1.0 / 3628800)));
    k = 0.5 * dt * ((1.0 - x2 * (1.0 / 6)) + x4 * ((1.0 / 120 - x2 * (1.0 / 5040)) + x4 * (1.0 / 362880)));
  } else {
    const double rate = std::sqrt(w.squaredNorm());
    c = std::cos(0.5 * rate * dt);
    k = std::sin(0.5 * rate * dt) / rate;
  }
  // c I + k Ω(ω), column by column: Eigen's comma initializer stores element by element, and the products
  // that read A by columns would wait for those stores.
  const Eigen::Vector3d kw = k * w;
  Eigen::Matrix4d a;
  a.col(0) = Eigen::Vector4d(c, kw(0), kw(1), kw(2));
  a.col(1) = Eigen::Vector4d(-kw(0), c, -kw(2), kw(1));
  a.col(2) = Eigen::Vector4d(-kw(1), kw(2), c, -kw(0));
  a.col(3) = Eigen::Vector4d(-kw(2), -kw(1), kw(0), c);
  return a;
}

/// q / ‖q‖ for a q whose norm is 1 up to rounding (after an orthogonal transition): one Newton step of
/// 1/√x at 1, exact to double precision there, with no square root or division.
inline Quat renormalised(const Quat& q) { return (1.5 - 0.5 * q.squaredNorm()) * q; }

}  // namespace mocap::filters
