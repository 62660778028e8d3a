// SPDX-License-Identifier: MIT
// ZYX Euler angles (paper eq. 5): round trips over a grid that includes gimbal lock, and to_euler against
// the printed formulas.
#include "mocap/filters/euler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "mocap/filters/quaternion.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

/// Difference of two angles folded into (−π, π], so that −180° and 180° compare equal.
double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

Quat about(int axis, double angle) {
  Quat q(std::cos(0.5 * angle), 0.0, 0.0, 0.0);
  q(1 + axis) = std::sin(0.5 * angle);
  return q;
}

std::vector<double> grid(double from_deg, double to_deg, double step_deg) {
  std::vector<double> out;
  for (double d = from_deg; d <= to_deg + 1e-9; d += step_deg) out.push_back(d * kDeg);
  return out;
}

TEST(FromEuler, ComposesYawPitchRollIntrinsically) {
  const EulerZyx e{0.3, -0.7, 2.1};
  const Quat expected =
      quat_mul<double>(quat_mul<double>(about(2, e.yaw), about(1, e.pitch)), about(0, e.roll));
  EXPECT_QUAT_NEAR(from_euler(e), expected, 1e-15);
  // Single-axis cases: 90° yaw turns the sensor's x onto the earth's y.
  EXPECT_QUAT_NEAR(from_euler({0.0, 0.0, 0.5 * kPi}), about(2, 0.5 * kPi), 1e-15);
  EXPECT_QUAT_NEAR(from_euler({0.0, 0.5 * kPi, 0.0}), about(1, 0.5 * kPi), 1e-15);
  EXPECT_QUAT_NEAR(from_euler({kPi, 0.0, 0.0}), about(0, kPi), 1e-15);
}

TEST(ToEuler, AgreesWithEquationFiveOnGenericQuaternions) {
  for (const Quat& q : test::random_unit_quats(200, 11)) {
    const double q0 = q(0), q1 = q(1), q2 = q(2), q3 = q(3);
    const double pitch = std::asin(2.0 * (q0 * q2 - q1 * q3));                                   // eq. 5a
    const double roll = std::atan2(2.0 * (q2 * q3 + q0 * q1), 1.0 - 2.0 * (q1 * q1 + q2 * q2));  // eq. 5b
    const double yaw = std::atan2(2.0 * (q1 * q2 + q0 * q3), 1.0 - 2.0 * (q2 * q2 + q3 * q3));   // eq. 5c
    const EulerZyx e = to_euler(q);
    EXPECT_NEAR(e.pitch, pitch, 1e-12);
    EXPECT_NEAR(angle_diff(e.roll, roll), 0.0, 1e-12);
    EXPECT_NEAR(angle_diff(e.yaw, yaw), 0.0, 1e-12);
    // The sign of q does not matter, nor its norm.
    const EulerZyx f = to_euler(-2.0 * q);
    EXPECT_NEAR(f.pitch, e.pitch, 1e-12);
    EXPECT_NEAR(angle_diff(f.roll, e.roll), 0.0, 1e-12);
    EXPECT_NEAR(angle_diff(f.yaw, e.yaw), 0.0, 1e-12);
  }
}

TEST(ToEuler, RoundTripsAnglesAwayFromGimbalLock) {
  for (double yaw : grid(-180.0, 180.0, 30.0)) {
    for (double pitch : grid(-85.0, 85.0, 17.0)) {
      for (double roll : grid(-180.0, 180.0, 30.0)) {
        const EulerZyx e = to_euler(from_euler({roll, pitch, yaw}));
        EXPECT_NEAR(e.pitch, pitch, 1e-12);
        EXPECT_NEAR(angle_diff(e.roll, roll), 0.0, 1e-12);
        EXPECT_NEAR(angle_diff(e.yaw, yaw), 0.0, 1e-12);
      }
    }
  }
}

TEST(ToEuler, AtAndNearGimbalLockStaysFiniteAndRoundTripsTheQuaternion) {
  for (double sign : {-1.0, 1.0}) {
    for (double offset : {0.0, 1e-9, 1e-7, 1e-5, 1e-3}) {
      const double pitch = sign * (0.5 * kPi - offset);
      for (double yaw : grid(-180.0, 180.0, 45.0)) {
        for (double roll : grid(-180.0, 180.0, 45.0)) {
          const Quat q = from_euler({roll, pitch, yaw});
          const EulerZyx e = to_euler(q);
          ASSERT_TRUE(std::isfinite(e.roll) && std::isfinite(e.pitch) && std::isfinite(e.yaw));
          EXPECT_LE(std::abs(e.pitch), 0.5 * kPi);
          EXPECT_QUAT_NEAR(from_euler(e), q, 1e-4)
              << "pitch offset " << offset << " roll " << roll << " yaw " << yaw;
        }
      }
    }
  }
}

TEST(ToEuler, PutsTheLockedRollIntoYaw) {
  // At pitch +90°, Rz(ψ) Ry(90°) Rx(φ) = Rz(ψ − φ) Ry(90°): only ψ − φ is observable.
  const EulerZyx e = to_euler(from_euler({0.4, 0.5 * kPi, 1.0}));
  EXPECT_EQ(e.roll, 0.0);
  EXPECT_NEAR(e.yaw, 0.6, 1e-7);
  EXPECT_NEAR(e.pitch, 0.5 * kPi, 1e-7);
}

}  // namespace
}  // namespace mocap::filters
