// SPDX-License-Identifier: MIT
// The 7-state EKF [q; b] as the robust filter first wrote it: the predict as the dense product F P Fᵀ
// and the measurements as zero-padded 7-column H through the generic kalman_update. It exists only to be
// compared with the structured algebra of attitude_bias_covariance.hpp.
#pragma once

#include <Eigen/Core>

#include "mocap/filters/kalman_update.hpp"

namespace mocap::reference {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// P ← F P Fᵀ + Q, F = [A −G; 0 I], Q = diag(σ_ω² G Gᵀ, σ_b² I), as dense 7×7 products.
inline void predict_dense(Mat7& P, const Eigen::Matrix4d& A, const Eigen::Matrix<double, 4, 3>& G,
                          double gyro_variance, double bias_variance) {
  Mat7 f = Mat7::Identity();
  f.topLeftCorner<4, 4>() = A;
  f.topRightCorner<4, 3>() = -G;
  P = f * P * f.transpose();
  P.topLeftCorner<4, 4>() += gyro_variance * G * G.transpose();
  P.bottomRightCorner<3, 3>().diagonal().array() += bias_variance;
}

/// A measurement of the quaternion alone through the dense update with H = [H_q 0].
template <int M>
Vec7 update_attitude_dense(Mat7& P, const Eigen::Matrix<double, M, 4>& H_q, double r,
                           const Eigen::Matrix<double, M, 1>& residual) {
  Eigen::Matrix<double, M, 7> h = Eigen::Matrix<double, M, 7>::Zero();
  h.template leftCols<4>() = H_q;
  return filters::kalman_update<7, M>(P, h, Eigen::Matrix<double, M, 1>::Constant(r), residual);
}

/// A direct measurement of the bias through the dense update with H = [0 I].
inline Vec7 update_bias_dense(Mat7& P, double r, const Eigen::Vector3d& residual) {
  Eigen::Matrix<double, 3, 7> h = Eigen::Matrix<double, 3, 7>::Zero();
  h.rightCols<3>().setIdentity();
  return filters::kalman_update<7, 3>(P, h, Eigen::Vector3d::Constant(r), residual);
}

}  // namespace mocap::reference
