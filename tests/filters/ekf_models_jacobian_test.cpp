// SPDX-License-Identifier: MIT
// The hand-written Jacobians of the EKF models against automatic differentiation of the templated
// models (and central differences as a backup), on and off the unit sphere.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <unsupported/Eigen/AutoDiff>
#include <vector>

#include "matrix_matchers.hpp"
#include "mocap/clients/simulated_motion.hpp"
#include "mocap/filters/ekf_models.hpp"
#include "mocap/filters/quaternion.hpp"
#include "numeric_jacobian.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

template <int N>
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// Seeds a dual vector: x with ∂x_i/∂x = e_i.
template <int N>
Eigen::Matrix<Dual<N>, N, 1> variables(const Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<Dual<N>, N, 1> out;
  for (int i = 0; i < N; ++i) out(i) = Dual<N>(x(i), N, i);
  return out;
}

template <int M, int N>
Eigen::Matrix<double, M, N> jacobian_of(const Eigen::Matrix<Dual<N>, M, 1>& y) {
  Eigen::Matrix<double, M, N> j;
  for (int r = 0; r < M; ++r) j.row(r) = y(r).derivatives().transpose();
  return j;
}

Eigen::Matrix<double, 3, 4> autodiff_h_jacobian(const Quat& q, const Eigen::Vector3d& v) {
  const Eigen::Matrix<Dual<4>, 3, 1> v_const = v.cast<Dual<4>>();
  return jacobian_of<3, 4>(h_vector<Dual<4>>(variables<4>(q), v_const));
}

/// ≥ 100 random unit quaternions followed by the same directions scaled to norms in [0.3, 3].
std::vector<Quat> unit_and_non_unit_quats() {
  std::vector<Quat> qs = test::random_unit_quats(120, 21);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> scale(0.3, 3.0);
  const std::size_t unit_count = qs.size();
  for (std::size_t i = 0; i < unit_count; ++i) qs.push_back(scale(rng) * qs[i]);
  return qs;
}

/// The vectors h_vector is used with: up in either frame, magnetic references with a dip, and a
/// non-unit generic vector.
std::vector<Eigen::Vector3d> reference_vectors() {
  return {up_axis(EarthFrame::kEnu), up_axis(EarthFrame::kNed),
          test::magnetic_field_E(EarthFrame::kEnu, test::kDefaultDip),
          test::magnetic_field_E(EarthFrame::kNed, test::kDefaultDip), Eigen::Vector3d(0.3, -1.2, 2.5)};
}

TEST(HVectorJacobian, EqualsAutoDiffJacobianOnAndOffTheUnitSphere) {
  for (const Eigen::Vector3d& v : reference_vectors()) {
    for (const Quat& q : unit_and_non_unit_quats()) {
      ASSERT_MATRIX_NEAR(h_vector_jacobian(q, v), autodiff_h_jacobian(q, v), 1e-12)
          << "q = " << test::describe(q);
    }
  }
}

TEST(HVectorJacobian, EqualsCentralDifferences) {
  for (const Eigen::Vector3d& v : reference_vectors()) {
    for (const Quat& q : unit_and_non_unit_quats()) {
      const auto h = [&](const Eigen::Vector4d& x) { return Eigen::Vector3d(h_vector<double>(x, v)); };
      const Eigen::Matrix<double, 3, 4> numeric = test::central_difference_jacobian<3, 4>(h, q);
      ASSERT_MATRIX_NEAR(h_vector_jacobian(q, v), numeric, 1e-8) << "q = " << test::describe(q);
    }
  }
}

TEST(HVector, IsHalfTheJacobianTimesQ) {
  // Euler's theorem for a form homogeneous of degree 2: H(q) q = 2 h(q).
  for (const Eigen::Vector3d& v : reference_vectors()) {
    for (const Quat& q : unit_and_non_unit_quats()) {
      ASSERT_MATRIX_NEAR(h_vector<double>(q, v), 0.5 * h_vector_jacobian(q, v) * q, 1e-12);
    }
  }
}

TEST(HVector, OnUnitQuaternionsIsTheEarthVectorInSensorCoordinates) {
  for (const Eigen::Vector3d& v : reference_vectors()) {
    for (const Quat& q : test::random_unit_quats(100, 23)) {
      // Independent of rotation_matrix: rotate by conj(q) with the sandwich product.
      const Quat sandwich =
          test::hamilton(test::hamilton(test::conjugate(q), Quat(0.0, v(0), v(1), v(2))), q);
      ASSERT_MATRIX_NEAR(h_vector<double>(q, v), sandwich.tail<3>(), 1e-14);
    }
  }
}

TEST(OmegaAndXi, BothComputeQTimesTheBodyRate) {
  const auto qs = unit_and_non_unit_quats();
  const auto ws = test::random_vectors(qs.size(), 2.0, 24);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const Quat product = test::hamilton(qs[i], Quat(0.0, ws[i](0), ws[i](1), ws[i](2)));
    ASSERT_MATRIX_NEAR(omega_matrix<double>(ws[i]) * qs[i], product, 1e-14);
    ASSERT_MATRIX_NEAR(xi_matrix<double>(qs[i]) * ws[i], product, 1e-14);
  }
}

TEST(Transition, JacobianWithRespectToTheRateIsHalfDtXi) {
  const auto qs = unit_and_non_unit_quats();
  const auto ws = test::random_vectors(qs.size(), 3.0, 25);
  for (double dt : {1e-3, 0.01, 0.1}) {
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const Eigen::Matrix<Dual<3>, 4, 1> q_const = qs[i].cast<Dual<3>>();
      const Eigen::Matrix<Dual<3>, 4, 1> propagated = transition<Dual<3>>(variables<3>(ws[i]), dt) * q_const;
      const Eigen::Matrix<double, 4, 3> jacobian = jacobian_of<4, 3>(propagated);
      ASSERT_MATRIX_NEAR(jacobian, (0.5 * dt) * xi_matrix<double>(qs[i]), 1e-15);
    }
  }
}

TEST(Transition, IsFirstOrderExponential) {
  const auto qs = test::random_unit_quats(50, 26);
  const auto ws = test::random_vectors(50, 1.5, 27);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const double dt = 0.01;
    ASSERT_MATRIX_NEAR(transition<double>(ws[i], dt) * qs[i],
                       qs[i] + 0.5 * dt * test::hamilton(qs[i], Quat(0.0, ws[i](0), ws[i](1), ws[i](2))),
                       1e-15);
  }
}

// The series branch (θ/2 < 0.1 rad) and the sin/cos branch both equal q ⊗ exp(ω dt), from rates far
// below to far above the switch.
TEST(Transition, ExactIsTheRotationByTheRateTimesDt) {
  const auto qs = test::random_unit_quats(50, 28);
  const auto axes = test::random_vectors(50, 1.0, 29);
  for (double rate : {0.0, 1e-6, 0.1, 5.0, 19.99, 20.01, 40.0, 300.0}) {
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const double dt = 0.01;
      const Eigen::Vector3d w = rate * axes[i];
      const Quat expected = test::hamilton(qs[i], quat_from_rotation_vector(w * dt));
      const Quat actual = transition_exact(w, dt) * qs[i];
      ASSERT_MATRIX_NEAR(actual, expected, 1e-15) << "rate " << rate;
      ASSERT_NEAR(actual.norm(), 1.0, 1e-15);
      ASSERT_MATRIX_NEAR(renormalised(actual), actual.normalized(), 3e-16);  // an ulp of 1
    }
  }
}

}  // namespace
}  // namespace mocap::filters
