// SPDX-License-Identifier: MIT
// Element-wise comparison of Eigen matrices with a message that points at the first bad element.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

namespace mocap::test {

template <class A, class B>
::testing::AssertionResult assert_matrix_near(const char* a_expr, const char* b_expr, const char* tol_expr,
                                              const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                              double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << a_expr << " is " << a.rows() << "x" << a.cols() << " but "
                                         << b_expr << " is " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double diff = std::abs(double(a(r, c)) - double(b(r, c)));
      if (!(diff <= tol)) {
        return ::testing::AssertionFailure()
               << a_expr << " and " << b_expr << " differ at (" << r << ", " << c << "): " << a(r, c)
               << " vs " << b(r, c) << ", |diff| = " << diff << " > " << tol_expr << " = " << tol << "\n"
               << a_expr << " =\n"
               << a << "\n"
               << b_expr << " =\n"
               << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace mocap::test

#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::mocap::test::assert_matrix_near, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::mocap::test::assert_matrix_near, a, b, tol)
