// SPDX-License-Identifier: MIT
// Central-difference Jacobians: the backup check for the analytic and AutoDiff ones.
#pragma once

#include <Eigen/Core>

namespace mocap::test {

/// ∂f/∂x at x by central differences, f: R^N → R^M. The error is O(step²) plus rounding of order
/// ε·|f|/step, so step ≈ 1e-5 gives about 1e-10 for the quadratic models here.
template <int M, int N, class F>
Eigen::Matrix<double, M, N> central_difference_jacobian(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                                        double step = 1e-5) {
  Eigen::Matrix<double, M, N> jacobian;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, N, 1> plus = x;
    Eigen::Matrix<double, N, 1> minus = x;
    plus(i) += step;
    minus(i) -= step;
    jacobian.col(i) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return jacobian;
}

}  // namespace mocap::test
