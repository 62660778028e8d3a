// SPDX-License-Identifier: MIT
// RobustTwoStageEkf from power-on: a sensor at rest in a random orientation with a random gyro bias must
// have its tilt within 1° after 0.5 s and its heading within 2° after 2 s, and a sparse magnetometer in
// arbitrary units (as real hardware sends: 20 Hz, NaN in the rows between, norm about 1) must set the
// heading from its first sample, whenever that comes, without the estimate turning afterwards.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "filter_checks.hpp"
#include "filter_runs.hpp"
#include "mocap/clients/simulated_motion.hpp"
#include "mocap/filters/robust_two_stage_ekf.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

using test::kDeg;

constexpr double kRateHz = 100.0;
constexpr double kMaxBias = 2.0 * kDeg;  // rad/s: VQF's bias clip, a poorly calibrated MEMS gyro

std::size_t at(double t) { return static_cast<std::size_t>(std::llround(t * kRateHz)); }

/// Gyro biases drawn uniformly from the ball of radius kMaxBias.
std::vector<Eigen::Vector3d> random_biases(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto directions = test::random_vectors(count, 1.0, seed + 1);
  std::vector<Eigen::Vector3d> out;
  for (const auto& d : directions) out.push_back(kMaxBias * std::cbrt(unit(rng)) * d);
  return out;
}

/// A sensor at rest in `q` from power-on, with the noise of a real sensor and gyro bias `bias`.
test::MotionSpec at_rest(const Quat& q, const Eigen::Vector3d& bias, std::uint64_t seed) {
  test::MotionSpec spec;
  spec.trajectory = test::static_pose(q);
  spec.duration_s = 3.0;
  spec.start_stamp_ns = 0;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  spec.gyro_bias = bias;
  spec.seed = seed;
  return spec;
}

struct StartupErrors {
  double tilt_worst = 0.0;     ///< rad, at 0.5 s
  double heading_worst = 0.0;  ///< rad, at 2 s
};

StartupErrors startup_errors(const RobustTwoStageEkfParams& params, std::size_t cases) {
  const auto qs = test::random_unit_quats(cases, 141);
  const auto biases = random_biases(cases, 142);
  StartupErrors worst;
  for (std::size_t i = 0; i < cases; ++i) {
    const test::SimulatedTrace trace = test::simulate(at_rest(qs[i], biases[i], 143 + i));
    RobustTwoStageEkf ekf(params);
    const std::vector<Quat> out = test::run_filter(ekf, trace.samples);
    const double tilt = test::inclination_error(out[at(0.5)], trace.truth[at(0.5)]);
    const double heading = test::heading_error(out[at(2.0)], trace.truth[at(2.0)]);
    worst.tilt_worst = std::max(worst.tilt_worst, tilt);
    worst.heading_worst = std::max(worst.heading_worst, heading);
    EXPECT_LT(tilt, 1.0 * kDeg) << "case " << i << ", q = " << test::describe(qs[i]) << ", bias "
                                << biases[i].transpose() / kDeg << " deg/s";
    EXPECT_LT(heading, 2.0 * kDeg) << "case " << i << ", q = " << test::describe(qs[i]) << ", bias "
                                   << biases[i].transpose() / kDeg << " deg/s";
  }
  return worst;
}

TEST(RobustTwoStageEkfStartup, TiltWithinADegreeAtHalfASecondAndHeadingWithinTwoAtTwoSeconds) {
  const StartupErrors worst = startup_errors({}, 100);
  std::cout << "from power-on at rest, 100 random orientations and biases up to " << kMaxBias / kDeg
            << " deg/s: worst tilt error at 0.5 s " << worst.tilt_worst / kDeg
            << " deg, worst heading error at 2 s " << worst.heading_worst / kDeg << " deg\n";
}

// The start-up phase ends at the first rest, whose mean gyro measures the bias at once, or after
// init_time in motion; the diagnostics say so.
TEST(RobustTwoStageEkfStartup, EndsAtTheFirstRestOrAfterInitTime) {
  const RobustTwoStageEkfParams params;
  const test::SimulatedTrace still =
      test::simulate(at_rest(test::check_truth(), Eigen::Vector3d(0.01, -0.02, 0.015), 161));
  RobustTwoStageEkf ekf(params);
  std::size_t first_rest = 0;
  for (std::size_t k = 0; k < still.samples.size(); ++k) {
    ekf.update(still.samples[k]);
    const RobustTwoStageEkfDiagnostics& d = ekf.diagnostics();
    if (first_rest == 0 && d.at_rest) first_rest = k;
    ASSERT_EQ(d.initialising, first_rest == 0) << "sample " << k;
    ASSERT_TRUE(d.bias_estimated);
    if (first_rest == 0) {
      ASSERT_EQ(d.gyr_bias_S, Eigen::Vector3d::Zero()) << "the bias is held while starting up";
    }
  }
  EXPECT_NEAR(static_cast<double>(first_rest) / kRateHz, params.rest_time, 0.02);
  EXPECT_LT(ekf.diagnostics().gyr_bias_sigma.maxCoeff(), 1e-3);
  EXPECT_LT((ekf.state().gyr_bias_S - Eigen::Vector3d(0.01, -0.02, 0.015)).norm(), 1e-3);

  test::MotionSpec spec = at_rest(test::check_truth(), Eigen::Vector3d::Zero(), 162);
  spec.trajectory =
      test::wobble(test::check_truth(), Eigen::Vector3d(0.6, 0.4, 1.0), Eigen::Vector3d(0.23, 0.17, 0.11));
  spec.duration_s = params.init_time + 1.0;
  RobustTwoStageEkf moving(params);
  for (const ImuSample& s : test::simulate(spec).samples) {
    moving.update(s);
    ASSERT_FALSE(moving.diagnostics().at_rest);
    ASSERT_EQ(moving.diagnostics().initialising, static_cast<double>(s.stamp_ns) * 1e-9 < params.init_time)
        << "at " << s.stamp_ns << " ns";
  }
}

/// `trace` with its magnetometer as real hardware may send it: one reading every `every` samples from
/// sample `first` on (NaN in the rows between, as a 20 Hz magnetometer beside a 100 Hz gyro), in units
/// where the field's norm is `scale` times the simulated one.
test::SimulatedTrace sparse_scaled_mag(test::SimulatedTrace trace, std::size_t first, std::size_t every,
                                       double scale) {
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    ImuSample& s = trace.samples[i];
    if (i < first || (i - first) % every != 0) {
      s.mag_S.setConstant(std::numeric_limits<double>::quiet_NaN());
    } else {
      s.mag_S *= scale;
    }
  }
  return trace;
}

// The held-out recording's case: the first rows carry no magnetometer, then a 20 Hz one in units with
// norm about 1. The heading comes from the first field sample, the estimate holds still afterwards, and
// the filter does the same whatever the field's unit.
TEST(RobustTwoStageEkfStartup, SparseMagnetometerInAnyUnitSetsTheHeadingAtItsFirstSample) {
  constexpr std::size_t kCases = 20;
  constexpr std::size_t kFirstMag = 7;  // 70 ms after power-on
  const auto qs = test::random_unit_quats(kCases, 151);
  const auto biases = random_biases(kCases, 152);
  double worst_at_first = 0.0, worst_turn = 0.0, worst_unit_difference = 0.0;
  for (std::size_t i = 0; i < kCases; ++i) {
    test::MotionSpec spec = at_rest(qs[i], biases[i], 153 + i);
    spec.duration_s = 10.0;
    const test::SimulatedTrace micro_tesla = test::simulate(spec);
    const test::SimulatedTrace unit_norm = sparse_scaled_mag(micro_tesla, kFirstMag, 5, 1.0 / spec.mag_norm);
    RobustTwoStageEkf ekf;
    std::vector<Quat> out;
    for (std::size_t k = 0; k < unit_norm.samples.size(); ++k) {
      ekf.update(unit_norm.samples[k]);
      out.push_back(ekf.state().q_StoE);
      ASSERT_EQ(ekf.diagnostics().heading_initialised, k >= kFirstMag) << "case " << i << ", sample " << k;
    }
    const double at_first = test::heading_error(out[kFirstMag], unit_norm.truth[kFirstMag]);
    worst_at_first = std::max(worst_at_first, at_first);
    EXPECT_LT(at_first, 3.0 * kDeg) << "case " << i;
    EXPECT_LT(test::heading_error(out[at(2.0)], unit_norm.truth[at(2.0)]), 2.0 * kDeg) << "case " << i;
    // Standing still, the estimate must not turn (the held-out thigh turned 34° in 1.8 s).
    double turn = 0.0;
    for (std::size_t k = kFirstMag; k < out.size(); ++k)
      turn = std::max(turn, test::rotation_angle(out[k], out[kFirstMag]));
    worst_turn = std::max(worst_turn, turn);
    EXPECT_LT(turn, 3.0 * kDeg) << "case " << i;
    // Every threshold is relative: the same readings in µT or in thousandths of the norm give the same.
    for (double scale : {spec.mag_norm, 1e-3}) {
      RobustTwoStageEkf other;
      const std::vector<Quat> other_out = test::run_filter(
          other, sparse_scaled_mag(micro_tesla, kFirstMag, 5, scale / spec.mag_norm).samples);
      worst_unit_difference = std::max(
          worst_unit_difference, test::error_stats(out, other_out, 0, out.size(), test::rotation_angle).max);
    }
  }
  std::cout << "20 Hz magnetometer from sample " << kFirstMag
            << ", norm 1: worst heading error at its first sample " << worst_at_first / kDeg
            << " deg; largest turn of the estimate afterwards, standing still, " << worst_turn / kDeg
            << " deg; largest difference between units " << worst_unit_difference << " rad\n";
  EXPECT_LT(worst_unit_difference, 1e-9);
}

}  // namespace
}  // namespace mocap::filters
