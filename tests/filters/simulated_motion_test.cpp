// SPDX-License-Identifier: MIT
// The simulator the filter tests trust as ground truth: its readings must be consistent with its truth.
#include "mocap/clients/simulated_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "matrix_matchers.hpp"
#include "mocap/filters/quaternion.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

test::MotionSpec wobbling(EarthFrame frame) {
  test::MotionSpec spec;
  spec.trajectory = test::wobble(Quat(0.5, 0.5, -0.5, 0.5), Eigen::Vector3d(0.8, 0.5, 1.5),
                                 Eigen::Vector3d(0.3, 0.21, 0.13));
  spec.frame = frame;
  spec.duration_s = 20.0;
  return spec;
}

TEST(SimulatedMotion, GyroIntegratesExactlyToTheTruth) {
  const test::SimulatedTrace trace = test::simulate(wobbling(EarthFrame::kEnu));
  Quat q = trace.truth.front();
  for (std::size_t k = 1; k < trace.samples.size(); ++k) {
    q = quat_mul<double>(q, quat_from_rotation_vector(trace.samples[k].gyr_S * 0.01));
    ASSERT_QUAT_NEAR(q, trace.truth[k], 1e-10) << "sample " << k;
  }
}

TEST(SimulatedMotion, StaticReadingsAreGravityUpAndTheDippedField) {
  for (EarthFrame frame : {EarthFrame::kEnu, EarthFrame::kNed}) {
    test::MotionSpec spec = wobbling(frame);
    spec.trajectory = test::static_pose(Quat(0.5, 0.5, -0.5, 0.5));
    const test::SimulatedTrace trace = test::simulate(spec);
    for (const ImuSample& s : trace.samples) {
      const Eigen::Matrix3d c = rotation_matrix<double>(trace.truth.front());
      ASSERT_MATRIX_NEAR(c * s.acc_S, kStandardGravity * up_axis(frame), 1e-12);
      ASSERT_MATRIX_NEAR(s.gyr_S, Eigen::Vector3d::Zero(), 1e-12);
      const Eigen::Vector3d m_E = c * s.mag_S;
      EXPECT_NEAR(m_E.norm(), spec.mag_norm, 1e-12);
      EXPECT_NEAR(std::asin(-m_E.dot(up_axis(frame)) / m_E.norm()), spec.dip_rad, 1e-12);
      EXPECT_NEAR(m_E.dot(north_axis(frame).cross(up_axis(frame))), 0.0, 1e-12) << "no east component";
    }
  }
}

TEST(SimulatedMotion, LinearAccelerationAppearsOnlyInItsStretch) {
  test::MotionSpec spec = wobbling(EarthFrame::kEnu);
  spec.accel_stretches = {{5.0, 7.0, Eigen::Vector3d(3.0, 0.0, 0.0), 0.25}};
  const test::SimulatedTrace trace = test::simulate(spec);
  for (std::size_t k = 0; k < trace.samples.size(); ++k) {
    const double t = 0.01 * static_cast<double>(k);
    const Eigen::Vector3d a_E = rotation_matrix<double>(trace.truth[k]) * trace.samples[k].acc_S -
                                kStandardGravity * Eigen::Vector3d::UnitZ();
    const double expected =
        t >= 5.0 && t < 7.0 ? 3.0 * std::sin(2.0 * std::numbers::pi * 0.25 * (t - 5.0)) : 0.0;
    ASSERT_MATRIX_NEAR(a_E, Eigen::Vector3d(expected, 0.0, 0.0), 1e-12) << "t = " << t;
  }
}

TEST(SimulatedMotion, NoiseAndBiasHaveTheRequestedStatisticsAndAreSeeded) {
  test::MotionSpec spec = wobbling(EarthFrame::kEnu);
  spec.trajectory = test::static_pose(Quat(1.0, 0.0, 0.0, 0.0));
  spec.duration_s = 200.0;
  spec.gyro_noise = 0.02;
  spec.accel_noise = 0.3;
  spec.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.03);
  const test::SimulatedTrace trace = test::simulate(spec);
  Eigen::Vector3d gyr_sum = Eigen::Vector3d::Zero(), acc_sq = Eigen::Vector3d::Zero();
  for (const ImuSample& s : trace.samples) {
    gyr_sum += s.gyr_S;
    acc_sq += (s.acc_S - kStandardGravity * Eigen::Vector3d::UnitZ()).cwiseAbs2();
  }
  const double n = static_cast<double>(trace.samples.size());
  ASSERT_MATRIX_NEAR(gyr_sum / n, spec.gyro_bias, 5.0 * spec.gyro_noise / std::sqrt(n));
  ASSERT_MATRIX_NEAR((acc_sq / n).cwiseSqrt(), Eigen::Vector3d::Constant(spec.accel_noise),
                     0.03 * spec.accel_noise);

  const test::SimulatedTrace again = test::simulate(spec);
  EXPECT_EQ(again.samples[123].acc_S, trace.samples[123].acc_S);
  spec.seed += 1;
  EXPECT_NE(test::simulate(spec).samples[123].acc_S, trace.samples[123].acc_S);
}

}  // namespace
}  // namespace mocap::filters
