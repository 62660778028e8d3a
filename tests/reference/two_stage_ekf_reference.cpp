// SPDX-License-Identifier: MIT
#include "two_stage_ekf_reference.hpp"

#include <cmath>

namespace mocap::reference {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Ω(ω) of eq. 13 for q̇ = ½ Ω(ω) q, entry by entry.
MatrixXd omega(const Eigen::Vector3d& w) {
  MatrixXd m(4, 4);
  m << 0, -w(0), -w(1), -w(2), w(0), 0, w(2), -w(1), w(1), -w(2), 0, w(0), w(2), w(1), -w(0), 0;
  return m;
}

/// ∂(Ω(ω) q)/∂ω: how gyro noise enters q (Q of eq. 15).
MatrixXd xi(const VectorXd& q) {
  MatrixXd m(4, 3);
  m << -q(1), -q(2), -q(3), q(0), -q(3), q(2), q(3), q(0), -q(1), -q(2), q(1), q(0);
  return m;
}

/// The paper's h₁ (eq. 14): gravity direction in the sensor frame.
VectorXd h1(const VectorXd& q) {
  VectorXd h(3);
  h << 2 * (q(1) * q(3) - q(0) * q(2)), 2 * (q(0) * q(1) + q(2) * q(3)),
      q(0) * q(0) - q(1) * q(1) - q(2) * q(2) + q(3) * q(3);
  return h;
}

MatrixXd h1_jacobian(const VectorXd& q) {
  MatrixXd h(3, 4);
  h << -q(2), q(3), -q(0), q(1),  //
      q(1), q(0), q(3), q(2),     //
      q(0), -q(1), -q(2), q(3);
  return 2 * h;
}

/// h₂ (eq. 22) for a reference field m_E = [0, b, c] (east, north, up): C(q)ᵀ m_E.
VectorXd h2(const VectorXd& q, double b, double c) {
  VectorXd h(3);
  h << 2 * (q(1) * q(2) + q(0) * q(3)) * b + 2 * (q(1) * q(3) - q(0) * q(2)) * c,
      (q(0) * q(0) - q(1) * q(1) + q(2) * q(2) - q(3) * q(3)) * b + 2 * (q(2) * q(3) + q(0) * q(1)) * c,
      2 * (q(2) * q(3) - q(0) * q(1)) * b + (q(0) * q(0) - q(1) * q(1) - q(2) * q(2) + q(3) * q(3)) * c;
  return h;
}

MatrixXd h2_jacobian(const VectorXd& q, double b, double c) {
  MatrixXd h(3, 4);
  h << q(3) * b - q(2) * c, q(2) * b + q(3) * c, q(1) * b - q(0) * c, q(0) * b + q(1) * c,   //
      q(0) * b + q(1) * c, -q(1) * b + q(0) * c, q(2) * b + q(3) * c, -q(3) * b + q(2) * c,  //
      -q(1) * b + q(0) * c, -q(0) * b - q(1) * c, q(3) * b - q(2) * c, q(2) * b + q(3) * c;
  return 2 * h;
}

/// C(q) of eq. 4.
Eigen::Matrix3d rotation(const VectorXd& q) {
  Eigen::Matrix3d c;
  c << 1 - 2 * (q(2) * q(2) + q(3) * q(3)), 2 * (q(1) * q(2) - q(0) * q(3)), 2 * (q(1) * q(3) + q(0) * q(2)),
      2 * (q(1) * q(2) + q(0) * q(3)), 1 - 2 * (q(1) * q(1) + q(3) * q(3)), 2 * (q(2) * q(3) - q(0) * q(1)),
      2 * (q(1) * q(3) - q(0) * q(2)), 2 * (q(2) * q(3) + q(0) * q(1)), 1 - 2 * (q(1) * q(1) + q(2) * q(2));
  return c;
}

}  // namespace

TwoStageEkfReference::TwoStageEkfReference(const ReferenceParams& params, const VectorXd& q0,
                                           const MatrixXd& P0)
    : params_(params), q_(q0), P_(P0) {}

void TwoStageEkfReference::step(const Eigen::Vector3d& gyr, const Eigen::Vector3d& acc,
                                const Eigen::Vector3d& mag, double dt) {
  const MatrixXd I = MatrixXd::Identity(4, 4);
  // Eq. 13 with eq. 3, and eq. 15 with Q = (dt/2)² Ξ σ_ω² Ξᵀ.
  const MatrixXd A = I + dt / 2 * omega(gyr);
  const MatrixXd G = dt / 2 * xi(q_);
  P_ = A * P_ * A.transpose() + params_.gyro_noise * params_.gyro_noise * G * G.transpose();
  q_ = A * q_;
  q_ /= q_.norm();

  // Stage 1: eq. 16 (with |·|), gain eq. 19, correction eq. 20 restricted by eq. 21, covariance eq. 23.
  const double r1 =
      params_.k_a * std::abs(acc.norm() - params_.gravity) + params_.accel_noise * params_.accel_noise;
  const MatrixXd H1 = h1_jacobian(q_);
  const MatrixXd K1 =
      P_ * H1.transpose() * (H1 * P_ * H1.transpose() + r1 * MatrixXd::Identity(3, 3)).inverse();
  VectorXd dq1 = K1 * (acc / acc.norm() - h1(q_));
  P_ = (I - K1 * H1) * P_;
  dq1(3) = 0;
  q_ = q_ + dq1;
  q_ /= q_.norm();

  if (!mag.allFinite()) return;
  // Stage 2: reference field with the measured dip, turned onto north; gain eq. 24, correction eq. 25
  // restricted by eq. 26, covariance eq. 27 (with K₂).
  const Eigen::Vector3d m = mag / mag.norm();
  const Eigen::Vector3d b_E = rotation(q_) * m;
  const double north = std::sqrt(b_E(0) * b_E(0) + b_E(1) * b_E(1));
  const double up = b_E(2);
  const MatrixXd H2 = h2_jacobian(q_, north, up);
  const MatrixXd K2 =
      P_ * H2.transpose() *
      (H2 * P_ * H2.transpose() + params_.mag_noise * params_.mag_noise * MatrixXd::Identity(3, 3)).inverse();
  VectorXd dq2 = K2 * (m - h2(q_, north, up));
  P_ = (I - K2 * H2) * P_;
  dq2(1) = 0;
  dq2(2) = 0;
  q_ = q_ + dq2;
  q_ /= q_.norm();
}

}  // namespace mocap::reference
