// SPDX-License-Identifier: MIT
// The structured 7-state algebra (attitude_bias_covariance.hpp) against the dense products it replaced
// (tests/reference/attitude_bias_dense.hpp), on random states and covariances: equal to rounding, and
// what the structured form promises on top (P stays symmetric).
#include "mocap/filters/attitude_bias_covariance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "attitude_bias_dense.hpp"
#include "mocap/filters/ekf_models.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

/// Largest element difference relative to the largest element of `scale`: for a covariance, the one
/// before the update, since an update that learns much subtracts nearly equal numbers.
template <class A, class B, class C>
double relative_difference(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected,
                           const Eigen::MatrixBase<C>& scale) {
  return (actual - expected).cwiseAbs().maxCoeff() / scale.cwiseAbs().maxCoeff();
}
template <class A, class B>
double relative_difference(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected) {
  return relative_difference(actual, expected, expected);
}

/// Random symmetric positive definite covariances with the filter's scales: quaternion variances around
/// 1e-2..1e-6, bias variances around 1e-4..1e-8, correlated.
class RandomStates {
 public:
  explicit RandomStates(std::uint64_t seed) : rng_(seed) {}

  Mat7 covariance() {
    Mat7 c;
    for (int i = 0; i < c.size(); ++i) c(i) = normal_(rng_);
    Vec7 scale;
    for (int i = 0; i < 7; ++i) scale(i) = std::pow(10.0, uniform(i < 4 ? -3.0 : -4.0, i < 4 ? -1.0 : -2.0));
    const Mat7 base = c * c.transpose() + 0.1 * Mat7::Identity();
    const Mat7 p = scale.asDiagonal() * base * scale.asDiagonal();
    return 0.5 * (p + p.transpose());  // symmetric to the last bit, as the filter keeps its P
  }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Eigen::Vector3d vector(double scale) {
    return scale * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

constexpr int kCases = 1000;
constexpr double kTolerance = 1e-12;

TEST(AttitudeBiasCovariance, PredictEqualsTheDenseProduct) {
  RandomStates random(71);
  const auto qs = test::random_unit_quats(kCases, 72);
  double worst = 0.0;
  for (int i = 0; i < kCases; ++i) {
    const Mat7 P = random.covariance();
    const double dt = random.uniform(1e-3, 5e-2);
    const Eigen::Matrix4d a = transition_exact(random.vector(2.0), dt);
    const Eigen::Matrix<double, 4, 3> g = (0.5 * dt) * xi_matrix(qs[i]);
    const double gyro_variance = std::pow(random.uniform(1e-3, 0.1), 2);
    const double bias_variance = std::pow(random.uniform(1e-6, 1e-3), 2) * dt;
    Mat7 expected = P;
    reference::predict_dense(expected, a, g, gyro_variance, bias_variance);
    Mat7 actual = P;
    predict_attitude_bias_covariance(actual, a, g, gyro_variance, bias_variance);
    const double difference = relative_difference(actual, expected, P);
    worst = std::max(worst, difference);
    ASSERT_LE(difference, kTolerance) << "case " << i;
    ASSERT_EQ(actual, actual.transpose()) << "case " << i;
  }
  std::cout << "predict: largest relative difference " << worst << "\n";
}

/// Runs `structured` and `dense` on copies of P; expects the same P and correction to kTolerance and the
/// structured P symmetric to the last bit. Returns the larger relative difference.
template <class Structured, class Dense>
double expect_same_update(const Mat7& P, const Structured& structured, const Dense& dense, const char* what,
                          int i) {
  Mat7 expected = P, actual = P;
  const Vec7 dx_expected = dense(expected);
  const Vec7 dx_actual = structured(actual);
  const double difference =
      std::max(relative_difference(actual, expected, P), relative_difference(dx_actual, dx_expected));
  EXPECT_LE(difference, kTolerance) << what << ", case " << i;
  EXPECT_EQ(actual, actual.transpose()) << what << ", case " << i;
  return difference;
}

TEST(AttitudeBiasCovariance, AttitudeUpdatesEqualTheDenseUpdate) {
  RandomStates random(73);
  const auto qs = test::random_unit_quats(kCases, 74);
  double worst = 0.0, worst_held = 0.0;
  for (int i = 0; i < kCases; ++i) {
    const Mat7 P = random.covariance();
    const double r = std::pow(random.uniform(1e-3, 0.5), 2);
    // Stage 1's 3-row Jacobian of the up axis, and stage 2's scalar heading row.
    const Eigen::Matrix<double, 3, 4> h3 = h_vector_jacobian(qs[i], random.vector(1.0).normalized());
    const Eigen::Matrix<double, 1, 4> h1 =
        2.0 * quat_mul<double>(Quat(0.0, 0.0, 0.0, 1.0), qs[i]).transpose();
    const Eigen::Vector3d residual3 = random.vector(0.05);
    const Eigen::Matrix<double, 1, 1> residual1(random.uniform(-0.5, 0.5));
    worst = std::max(
        {worst,
         expect_same_update(
             P, [&](Mat7& p) { return update_from_attitude<3>(p, h3, r, residual3); },
             [&](Mat7& p) { return reference::update_attitude_dense<3>(p, h3, r, residual3); }, "3 rows", i),
         expect_same_update(
             P, [&](Mat7& p) { return update_from_attitude<1>(p, h1, r, residual1); },
             [&](Mat7& p) { return reference::update_attitude_dense<1>(p, h1, r, residual1); }, "1 row", i)});
    // The held bias (start-up phase) against the Joseph form with the gain's bias rows zeroed.
    worst_held = std::max(
        {worst_held,
         expect_same_update(
             P, [&](Mat7& p) { return update_from_attitude<3>(p, h3, r, residual3, BiasUpdate::kHeld); },
             [&](Mat7& p) { return reference::update_attitude_held_joseph<3>(p, h3, r, residual3); },
             "3 rows, bias held", i),
         expect_same_update(
             P, [&](Mat7& p) { return update_from_attitude<1>(p, h1, r, residual1, BiasUpdate::kHeld); },
             [&](Mat7& p) { return reference::update_attitude_held_joseph<1>(p, h1, r, residual1); },
             "1 row, bias held", i)});
  }
  std::cout << "attitude updates: largest relative difference " << worst << "; bias held, against Joseph "
            << worst_held << "\n";
}

TEST(AttitudeBiasCovariance, BiasUpdateEqualsTheDenseUpdate) {
  RandomStates random(75);
  double worst = 0.0;
  for (int i = 0; i < kCases; ++i) {
    const Mat7 P = random.covariance();
    const double r = std::pow(random.uniform(1e-3, 0.05), 2);
    const Eigen::Vector3d residual = random.vector(0.01);
    worst = std::max(worst,
                     expect_same_update(
                         P, [&](Mat7& p) { return update_from_bias(p, r, residual); },
                         [&](Mat7& p) { return reference::update_bias_dense(p, r, residual); }, "bias", i));
  }
  std::cout << "bias update: largest relative difference " << worst << "\n";
}

}  // namespace
}  // namespace mocap::filters
