// SPDX-License-Identifier: MIT
// Closed-form checks of the quaternion helpers against hand-written products and rotations.
#include "mocap/filters/quaternion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "matrix_matchers.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

using test::random_unit_quats;
using test::random_vectors;

constexpr double kPi = std::numbers::pi;
const Quat kOne(1.0, 0.0, 0.0, 0.0);
const Quat kI(0.0, 1.0, 0.0, 0.0);
const Quat kJ(0.0, 0.0, 1.0, 0.0);
const Quat kK(0.0, 0.0, 0.0, 1.0);

Quat pure(const Eigen::Vector3d& v) { return Quat(0.0, v(0), v(1), v(2)); }

/// Rotation by `angle` about a unit axis, from the textbook formula.
Quat axis_angle(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Vector3d s = std::sin(0.5 * angle) * axis.normalized();
  return Quat(std::cos(0.5 * angle), s(0), s(1), s(2));
}

TEST(QuatMul, UnitImaginaryProductsFollowHamiltonsRules) {
  EXPECT_MATRIX_NEAR(quat_mul<double>(kI, kJ), kK, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(kJ, kK), kI, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(kK, kI), kJ, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(kJ, kI), -kK, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(kK, kJ), -kI, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(kI, kK), -kJ, 0.0);
  for (const Quat& u : {kI, kJ, kK}) EXPECT_MATRIX_NEAR(quat_mul<double>(u, u), -kOne, 0.0);
  EXPECT_MATRIX_NEAR(quat_mul<double>(quat_mul<double>(kI, kJ), kK), -kOne, 0.0);  // ijk = −1
}

TEST(QuatMul, MatchesTheProductOfScalarAndVectorParts) {
  const auto qs = random_unit_quats(50, 1);
  for (std::size_t i = 0; i + 1 < qs.size(); ++i) {
    const Quat p = 2.0 * qs[i], q = 0.5 * qs[i + 1];
    const Eigen::Vector3d pv = p.tail<3>(), qv = q.tail<3>();
    // (p0, p⃗)(q0, q⃗) = (p0 q0 − p⃗·q⃗, p0 q⃗ + q0 p⃗ + p⃗ × q⃗)
    const Eigen::Vector3d v = p(0) * qv + q(0) * pv + pv.cross(qv);
    EXPECT_MATRIX_NEAR(quat_mul<double>(p, q), Quat(p(0) * q(0) - pv.dot(qv), v(0), v(1), v(2)), 1e-15);
  }
}

TEST(QuatConj, InvertsUnitQuaternions) {
  for (const Quat& q : random_unit_quats(20, 2)) {
    EXPECT_MATRIX_NEAR(quat_mul<double>(q, quat_conj<double>(q)), kOne, 1e-15);
  }
}

TEST(Rotate, QuarterAndHalfTurnsAboutTheAxes) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(z, 0.5 * kPi), x), y, 1e-15);
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(x, 0.5 * kPi), y), z, 1e-15);
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(y, 0.5 * kPi), z), x, 1e-15);
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(z, kPi), x), -x, 1e-15);
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(x, kPi), z), -z, 1e-15);
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(y, -0.5 * kPi), x), z, 1e-15);
  // 120° about the diagonal cycles the axes.
  EXPECT_MATRIX_NEAR(rotate<double>(axis_angle(Eigen::Vector3d::Ones(), 2.0 * kPi / 3.0), x), y, 1e-15);
}

TEST(Rotate, EqualsSandwichProductAndRotationMatrix) {
  const auto qs = random_unit_quats(100, 3);
  const auto vs = random_vectors(100, 3.0, 4);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const Quat sandwich = quat_mul<double>(quat_mul<double>(qs[i], pure(vs[i])), quat_conj<double>(qs[i]));
    EXPECT_NEAR(sandwich(0), 0.0, 1e-14);
    EXPECT_MATRIX_NEAR(rotate<double>(qs[i], vs[i]), sandwich.tail<3>(), 1e-14);
    EXPECT_MATRIX_NEAR(rotation_matrix<double>(qs[i]) * vs[i], sandwich.tail<3>(), 1e-14);
    // Eigen's own quaternion convention is Hamilton too: an independent implementation.
    EXPECT_MATRIX_NEAR(rotate<double>(qs[i], vs[i]), to_eigen(qs[i]) * vs[i], 1e-14);
  }
}

TEST(InverseSqrtNearOne, EqualsOneOverTheSquareRootToAnUlpNearOneAndExactlyElsewhere) {
  // Near 1 the series: within an ulp of 1 of the correctly rounded 1/√x (the two roundings of 1.0 / sqrt
  // are off by as much).
  for (int i = -1000; i <= 1000; ++i) {
    const double x = 1.0 + 0.99e-4 * i / 1000.0;
    EXPECT_NEAR(inverse_sqrt_near_one(x), 1.0 / std::sqrt(x), 2.3e-16) << "x = " << x;
  }
  for (const double x : {0.5, 0.9998, 1.0002, 2.0, 4.0})
    EXPECT_EQ(inverse_sqrt_near_one(x), 1.0 / std::sqrt(x));
}

TEST(RotateInverse, EqualsTheConjugateSandwichAndUndoesRotate) {
  const auto qs = random_unit_quats(100, 5);
  const auto vs = random_vectors(100, 3.0, 6);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const Quat sandwich = quat_mul<double>(quat_mul<double>(quat_conj<double>(qs[i]), pure(vs[i])), qs[i]);
    EXPECT_MATRIX_NEAR(rotate_inverse<double>(qs[i], vs[i]), sandwich.tail<3>(), 1e-14);
    EXPECT_MATRIX_NEAR(rotate_inverse<double>(qs[i], vs[i]),
                       rotation_matrix<double>(qs[i]).transpose() * vs[i], 1e-14);
    EXPECT_MATRIX_NEAR(rotate_inverse<double>(qs[i], rotate<double>(qs[i], vs[i])), vs[i], 1e-14);
  }
}

TEST(RotationMatrix, IsOrthonormalWithDeterminantOne) {
  for (const Quat& q : random_unit_quats(50, 5)) {
    const Eigen::Matrix3d c = rotation_matrix<double>(q);
    EXPECT_NEAR((c * c.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(c.determinant(), 1.0, 1e-14);
  }
}

TEST(RotationVector, RoundTripsThroughTheExponentialMap) {
  const auto axes = random_vectors(30, 1.0, 6);
  for (const Eigen::Vector3d& axis : axes) {
    for (double angle : {1e-12, 1e-9, 1e-7, 1e-6, 2e-6, 1e-3, 0.5, 2.0, kPi - 1e-3, kPi - 1e-8}) {
      const Eigen::Vector3d rotvec = angle * axis;
      const Quat q = quat_from_rotation_vector(rotvec);
      EXPECT_QUAT_NEAR(q, axis_angle(axis, angle), 1e-15) << "angle " << angle;
      EXPECT_NEAR(q.norm(), 1.0, 1e-15);
      // Relative accuracy matters for tiny angles, absolute for large ones.
      EXPECT_MATRIX_NEAR(rotation_vector(q), rotvec, 1e-15 + 1e-12 * angle);
    }
  }
}

TEST(RotationVector, AngleStaysWithinZeroToPiForBothSigns) {
  for (const Quat& q : random_unit_quats(50, 7)) {
    const Eigen::Vector3d r = rotation_vector(q);
    EXPECT_MATRIX_NEAR(rotation_vector(-q), r, 1e-14);
    EXPECT_LE(r.norm(), kPi + 1e-15);
    EXPECT_QUAT_NEAR(quat_from_rotation_vector(r), q, 1e-14);
  }
  // A 3π/2 turn is the −π/2 turn the other way round.
  const Quat q = axis_angle(Eigen::Vector3d::UnitZ(), 1.5 * kPi);
  EXPECT_MATRIX_NEAR(rotation_vector(q), Eigen::Vector3d(0.0, 0.0, -0.5 * kPi), 1e-15);
}

TEST(Canonical, MapsQAndMinusQToTheSameUnitQuaternionWithNonNegativeW) {
  for (const Quat& q : random_unit_quats(50, 8)) {
    const Quat c = canonical(3.0 * q);
    EXPECT_GE(c(0), 0.0);
    EXPECT_NEAR(c.norm(), 1.0, 1e-15);
    EXPECT_MATRIX_NEAR(canonical(-q), c, 1e-15);
    EXPECT_QUAT_NEAR(c, q, 1e-15);
  }
}

TEST(AngleBetween, IsSignInvariantAndMatchesKnownRotations) {
  const auto qs = random_unit_quats(50, 9);
  const auto axes = random_vectors(50, 1.0, 10);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    for (double angle : {0.1, 1.0, 2.5, kPi}) {
      const Quat rotated = quat_mul<double>(axis_angle(axes[i], angle), qs[i]);
      EXPECT_NEAR(angle_between(qs[i], rotated), angle, 1e-7);
      EXPECT_NEAR(angle_between(qs[i], -rotated), angle, 1e-7);
      EXPECT_NEAR(angle_between(-qs[i], rotated), angle, 1e-7);
    }
    EXPECT_NEAR(angle_between(qs[i], -qs[i]), 0.0, 1e-7);
  }
}

TEST(EigenInterop, KeepsTheCoefficientOrder) {
  const Quat q(0.5, -0.5, 0.5, 0.5);
  const Eigen::Quaterniond e = to_eigen(q);
  EXPECT_EQ(e.w(), 0.5);
  EXPECT_EQ(e.x(), -0.5);
  EXPECT_EQ(e.y(), 0.5);
  EXPECT_EQ(e.z(), 0.5);
  EXPECT_MATRIX_NEAR(from_eigen(e), q, 0.0);
}

}  // namespace
}  // namespace mocap::filters
