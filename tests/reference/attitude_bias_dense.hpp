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

/// A measurement of the quaternion alone with the bias held (a Schmidt "consider" state), row after row
/// in the Joseph form P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ, valid for any gain, with K = P hᵀ / s and its
/// bias rows zeroed.
template <int M>
Vec7 update_attitude_held_joseph(Mat7& P, const Eigen::Matrix<double, M, 4>& H_q, double r,
                                 const Eigen::Matrix<double, M, 1>& residual) {
  Vec7 dx = Vec7::Zero();
  for (int i = 0; i < M; ++i) {
    Eigen::Matrix<double, 1, 7> h = Eigen::Matrix<double, 1, 7>::Zero();
    h.leftCols<4>() = H_q.row(i);
    const double s = (h * P * h.transpose())(0, 0) + r;
    Vec7 k = P * h.transpose() / s;
    k.tail<3>().setZero();
    dx += k * (residual(i) - (h * dx)(0, 0));
    const Mat7 a = Mat7::Identity() - k * h;
    P = a * P * a.transpose() + r * k * k.transpose();
  }
  return dx;
}

/// A direct measurement of the bias through the dense update with H = [0 I].
inline Vec7 update_bias_dense(Mat7& P, double r, const Eigen::Vector3d& residual) {
  Eigen::Matrix<double, 3, 7> h = Eigen::Matrix<double, 3, 7>::Zero();
  h.rightCols<3>().setIdentity();
  return filters::kalman_update<7, 3>(P, h, Eigen::Vector3d::Constant(r), residual);
}

}  // namespace mocap::reference
