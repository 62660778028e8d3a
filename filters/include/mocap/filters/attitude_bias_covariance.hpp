// SPDX-License-Identifier: MIT
// The covariance algebra of the 7-state EKF x = [q; b] (unit quaternion, gyro bias), written for the
// structure its matrices have instead of as dense 7×7 products (filters/README.md, "Structure in the
// algebra"): the transition F = [A −G; 0 I] is identity and zero in its bias rows, and every measurement
// sees either the quaternion only (H = [H_q 0]) or the bias only (H = [0 I]). Dense transcriptions of the
// same equations live in tests/reference, which the tests compare with these to rounding.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace mocap::filters {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// P ← F P Fᵀ + Q with F = [A −G; 0 I] and Q = diag(σ_ω² G Gᵀ, σ_b² I): the predict of eq. 15 with the
/// bias in the state. A is the quaternion transition, G = ∂(A q)/∂ω (so −G = ∂(A q)/∂b),
/// `gyro_variance` σ_ω² and `bias_variance` σ_b²·dt.
inline void predict_attitude_bias_covariance(Mat7& P, const Eigen::Matrix4d& A,
                                             const Eigen::Matrix<double, 4, 3>& G, double gyro_variance,
                                             double bias_variance) {
  // With N = A P_qb and W = G (P_bb + σ_ω² I):
  //   P_qb ← N − G P_bb = N − W + σ_ω² G
  //   P_qq ← A P_qq Aᵀ − N Gᵀ − G Nᵀ + G P_bb Gᵀ + σ_ω² G Gᵀ = A P_qq Aᵀ − Y − Yᵀ,  Y = (N − W/2) Gᵀ
  Eigen::Matrix3d bias_block = P.bottomRightCorner<3, 3>();
  bias_block.diagonal().array() += gyro_variance;
  const Eigen::Matrix4d p_qq = P.topLeftCorner<4, 4>();
  const Eigen::Matrix<double, 4, 3> p_qb = P.topRightCorner<4, 3>();
  const Eigen::Matrix<double, 4, 3> n = A * p_qb;
  const Eigen::Matrix<double, 4, 3> w = G * bias_block;
  const Eigen::Matrix4d y = (n - 0.5 * w) * G.transpose();
  const Eigen::Matrix4d a_p = A * p_qq;
  Eigen::Matrix4d p_qq_new = a_p * A.transpose() - y - y.transpose();
  // A P Aᵀ as computed is symmetric only to rounding; the updates keep what they are given.
  p_qq_new = 0.5 * (p_qq_new + p_qq_new.transpose()).eval();
  const Eigen::Matrix<double, 4, 3> p_qb_new = n - w + gyro_variance * G;
  P.topLeftCorner<4, 4>() = p_qq_new;
  P.topRightCorner<4, 3>() = p_qb_new;
  P.bottomLeftCorner<3, 4>() = p_qb_new.transpose();
  P.bottomRightCorner<3, 3>().diagonal().array() += bias_variance;
}

/// Whether a measurement of the quaternion may correct the bias through their covariance.
enum class BiasUpdate {
  kEstimated,  ///< the Kalman update of all 7 states
  /// The bias is a "consider" state (Schmidt): its estimate and variance stay, while the quaternion's
  /// update still accounts for it. For a gain with zero bias rows the Joseph form reduces to exactly
  /// this, so no Joseph product is needed.
  kHeld,
};

/// One scalar measurement with P Hᵀ = `pht` and H P Hᵀ + r = `s`: dx ← dx + K·innovation and
/// P ← (I − K H) P = P − (pht phtᵀ)/s with K = pht / s, each element formed as (pht_i pht_j)/s so that P
/// stays symmetric to the last bit; no M×M inverse is formed. With BiasUpdate::kHeld, K's bias rows are
/// zero: dx's bias part and P's bias block stay as they are.
inline void fuse_scalar(Mat7& P, Vec7& dx, const Vec7& pht, double s, double innovation, BiasUpdate bias) {
  // One division: a vector divided by a scalar divides every element, and divisions are slow.
  const double inv_s = 1.0 / s;
  if (bias == BiasUpdate::kEstimated) {
    for (int j = 0; j < 7; ++j) P.col(j) -= (pht * pht(j)) * inv_s;
    dx += (innovation * inv_s) * pht;
  } else {
    for (int j = 0; j < 7; ++j) P.col(j).head<4>() -= (pht.head<4>() * pht(j)) * inv_s;
    P.bottomLeftCorner<3, 4>() = P.topRightCorner<4, 3>().transpose();
    dx.head<4>() += (innovation * inv_s) * pht.head<4>();
  }
}

/// Update by a measurement of the quaternion alone, H = [H_q 0] (stages 1 and 2), with R = r I; returns
/// the state correction. The rows are fused one after another, which for a diagonal R is the same update
/// as all at once (eqs. 19, 23), as PX4's EKF2 fuses each axis.
template <int M>
Vec7 update_from_attitude(Mat7& P, const Eigen::Matrix<double, M, 4>& H_q, double r,
                          const Eigen::Matrix<double, M, 1>& residual,
                          BiasUpdate bias = BiasUpdate::kEstimated) {
  Vec7 dx = Vec7::Zero();
  for (int i = 0; i < M; ++i) {
    const Eigen::Vector4d h = H_q.row(i).transpose();
    const Vec7 pht = P.leftCols<4>() * h;
    fuse_scalar(P, dx, pht, h.dot(pht.head<4>()) + r, residual(i) - h.dot(dx.head<4>()), bias);
  }
  return dx;
}

/// Update by a direct measurement of the bias, H = [0 I] (the gyro at rest), with R = r I; returns the
/// state correction.
inline Vec7 update_from_bias(Mat7& P, double r, const Eigen::Vector3d& residual) {
  Vec7 dx = Vec7::Zero();
  for (int i = 0; i < 3; ++i) {
    const Vec7 pht = P.col(4 + i);
    fuse_scalar(P, dx, pht, pht(4 + i) + r, residual(i) - dx(4 + i), BiasUpdate::kEstimated);
  }
  return dx;
}

}  // namespace mocap::filters
