// SPDX-License-Identifier: MIT
// Quaternion comparisons for tests. q and −q are the same rotation, so every comparison here is
// sign-invariant, and none of them calls the library code under test (angle_between, canonical).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <vector>

#include "mocap/filters/conventions.hpp"

namespace mocap::test {

using filters::Quat;

/// Hamilton product, written out again so that the helpers below do not depend on quat_mul.
inline Quat hamilton(const Quat& p, const Quat& q) {
  return Quat(p(0) * q(0) - p(1) * q(1) - p(2) * q(2) - p(3) * q(3),
              p(0) * q(1) + p(1) * q(0) + p(2) * q(3) - p(3) * q(2),
              p(0) * q(2) - p(1) * q(3) + p(2) * q(0) + p(3) * q(1),
              p(0) * q(3) + p(1) * q(2) - p(2) * q(1) + p(3) * q(0));
}

inline Quat conjugate(const Quat& q) { return Quat(q(0), -q(1), -q(2), -q(3)); }

/// Rotation angle (rad) between two orientations. The atan2 form keeps full precision for tiny angles,
/// where 2·acos(|a·b|) would round to 0 below ~1e-8 rad.
inline double rotation_angle(const Quat& a_in, const Quat& b_in) {
  const Quat a = a_in.normalized();
  Quat b = b_in.normalized();
  if (a.dot(b) < 0.0) b = -b;
  return 4.0 * std::atan2((a - b).norm(), (a + b).norm());
}

/// Earth-frame correction rotation δ = after ⊗ conj(before): what an update did to the orientation.
inline Quat correction_rotation(const Quat& after, const Quat& before) {
  return hamilton(after.normalized(), conjugate(before.normalized()));
}

/// Heading part of an earth-frame rotation δ, 2·atan(|δz/δw|) (BROAD's heading error). Both earth frames
/// have their vertical on z, so this holds in ENU and NED.
inline double heading_angle(const Quat& delta) {
  return 2.0 * std::atan2(std::abs(delta(3)), std::abs(delta(0)));
}

/// Inclination (tilt) part of an earth-frame rotation δ, 2·acos(sqrt(δw² + δz²)), written with atan2
/// for precision near 0.
inline double inclination_angle(const Quat& delta) {
  return 2.0 * std::atan2(std::hypot(delta(1), delta(2)), std::hypot(delta(0), delta(3)));
}

inline std::string describe(const Quat& q) {
  std::ostringstream out;
  out.precision(17);
  out << "[" << q(0) << ", " << q(1) << ", " << q(2) << ", " << q(3) << "]";
  return out.str();
}

inline ::testing::AssertionResult assert_quat_near(const char* a_expr, const char* b_expr,
                                                   const char* tol_expr, const Quat& a, const Quat& b,
                                                   double tol_rad) {
  const double angle = rotation_angle(a, b);
  if (angle <= tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a_expr << " = " << describe(a) << " and " << b_expr << " = " << describe(b) << " differ by "
         << angle << " rad > " << tol_expr << " = " << tol_rad;
}

inline ::testing::AssertionResult assert_quat_near_except_heading(const char* a_expr, const char* b_expr,
                                                                  const char* tol_expr, const Quat& a,
                                                                  const Quat& b, double tol_rad) {
  const double angle = inclination_angle(correction_rotation(a, b));
  if (angle <= tol_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a_expr << " = " << describe(a) << " and " << b_expr << " = " << describe(b)
         << " differ in inclination by " << angle << " rad > " << tol_expr << " = " << tol_rad;
}

/// Uniformly distributed unit quaternions (normalised 4D Gaussians), the same for a given seed.
inline std::vector<Quat> random_unit_quats(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<Quat> out;
  out.reserve(count);
  while (out.size() < count) {
    // One draw after another, last component first: a constructor's arguments are evaluated in an order
    // the language leaves open (g++ right to left, clang left to right), and the suites' figures are g++'s.
    const double z = normal(rng), y = normal(rng), x = normal(rng), w = normal(rng);
    const Quat q(w, x, y, z);
    if (q.norm() > 1e-6) out.push_back(q.normalized());
  }
  return out;
}

/// Random vectors of a given norm, for measurements and rotation vectors.
inline std::vector<Eigen::Vector3d> random_vectors(std::size_t count, double norm, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> out;
  out.reserve(count);
  while (out.size() < count) {
    const double z = normal(rng), y = normal(rng), x = normal(rng);  // as in random_unit_quats
    const Eigen::Vector3d v(x, y, z);
    if (v.norm() > 1e-6) out.push_back(norm * v.normalized());
  }
  return out;
}

}  // namespace mocap::test

/// Same rotation within tol_rad radians, q ≡ −q.
#define EXPECT_QUAT_NEAR(a, b, tol_rad) EXPECT_PRED_FORMAT3(::mocap::test::assert_quat_near, a, b, tol_rad)
#define ASSERT_QUAT_NEAR(a, b, tol_rad) ASSERT_PRED_FORMAT3(::mocap::test::assert_quat_near, a, b, tol_rad)
/// Same up direction (roll and pitch) within tol_rad radians; heading may differ.
#define EXPECT_QUAT_NEAR_EXCEPT_HEADING(a, b, tol_rad) \
  EXPECT_PRED_FORMAT3(::mocap::test::assert_quat_near_except_heading, a, b, tol_rad)
#define ASSERT_QUAT_NEAR_EXCEPT_HEADING(a, b, tol_rad) \
  ASSERT_PRED_FORMAT3(::mocap::test::assert_quat_near_except_heading, a, b, tol_rad)
