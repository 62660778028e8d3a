// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace mocap::filters {

/// One EKF measurement update in the paper's form (eqs. 19/23 for stage 1, 24/27 for stage 2):
/// K = P Hᵀ (H P Hᵀ + R)⁻¹, P ← (I − K H) P. Returns the state correction K·residual; R is diagonal.
/// Fixed sizes throughout, so no heap allocation.
template <int N, int M>
Eigen::Matrix<double, N, 1> kalman_update(Eigen::Matrix<double, N, N>& P,
                                          const Eigen::Matrix<double, M, N>& H,
                                          const Eigen::Matrix<double, M, 1>& r_diag,
                                          const Eigen::Matrix<double, M, 1>& residual) {
  Eigen::Matrix<double, M, M> s = H * P * H.transpose();
  s.diagonal() += r_diag;
  const Eigen::Matrix<double, N, M> k = P * H.transpose() * s.inverse();
  P = (Eigen::Matrix<double, N, N>::Identity() - k * H) * P;
  // The printed form loses symmetry to rounding over many updates; restore it.
  P = 0.5 * (P + P.transpose()).eval();
  return k * residual;
}

}  // namespace mocap::filters
