// SPDX-License-Identifier: MIT
// Properties of the two-stage EKF: what each stage may change, unit norm, convergence and
// initialisation in both earth frames, state round trips, sample handling, and the paper's claim that
// the adaptive R₁ of eq. 16 protects the tilt from linear acceleration.
#include "mocap/filters/two_stage_ekf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "filter_checks.hpp"
#include "filter_runs.hpp"
#include "matrix_matchers.hpp"
#include "mocap/clients/simulated_motion.hpp"
#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

using test::correction_rotation;
using test::heading_angle;
using test::inclination_angle;

using test::kDeg;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TwoStageEkfParams paper_params(Decoupling decoupling, EarthFrame frame = EarthFrame::kEnu) {
  TwoStageEkfParams p = TwoStageEkfParams::paper();
  p.decoupling = decoupling;
  p.earth_frame = frame;
  return p;
}

TwoStageEkfState state_at(const Quat& q, const Eigen::Matrix4d& P) {
  TwoStageEkfState s;
  s.q_StoE = q;
  s.P = P;
  s.initialised = true;
  return s;
}

/// A random symmetric positive definite covariance with eigenvalues of order `scale`.
Eigen::Matrix4d random_covariance(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> normal;
  Eigen::Matrix4d b;
  for (int i = 0; i < 16; ++i) b(i) = normal(rng);
  return scale * (0.25 * b * b.transpose() + 0.1 * Eigen::Matrix4d::Identity());
}

Quat about_axis(const Eigen::Vector3d& axis, double angle) {
  return quat_from_rotation_vector(angle * axis.normalized());
}

/// Accelerometer reading of an orientation `tilt_error` away (about a random horizontal axis) from q,
/// with a norm off g, so that stage 1 has something to correct and R₁ is not at its floor.
Eigen::Vector3d perturbed_accel(const Quat& q, double tilt_error, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 2.0 * std::numbers::pi);
  std::uniform_real_distribution<double> norm_factor(0.7, 1.4);
  const double azimuth = uniform(rng);
  const Quat truth =
      quat_mul<double>(about_axis(Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0), tilt_error), q);
  return norm_factor(rng) * kStandardGravity * rotation_matrix<double>(truth).transpose() *
         Eigen::Vector3d::UnitZ();
}

TEST(TwoStageEkfGeometric, StageOneCorrectionHasNoHeading) {
  std::mt19937_64 rng(31);
  TwoStageEkf ekf(paper_params(Decoupling::kGeometric));
  for (const Quat& q : test::random_unit_quats(500, 32)) {
    ekf.set_state(state_at(q, random_covariance(rng, 1e-2)));
    ekf.correct_accel(perturbed_accel(q, 20.0 * kDeg, rng));
    const Quat delta = correction_rotation(ekf.state().q_StoE, q);
    ASSERT_LE(heading_angle(delta), 1e-12) << "q = " << test::describe(q);
    ASSERT_GT(inclination_angle(delta), 1e-4) << "the correction must do something";
  }
}

TEST(TwoStageEkfGeometric, StageTwoCorrectionHasNoInclinationSoRollAndPitchStay) {
  std::mt19937_64 rng(33);
  TwoStageEkf ekf(paper_params(Decoupling::kGeometric));
  const auto fields = test::random_vectors(500, 48.0, 34);
  const auto qs = test::random_unit_quats(500, 35);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    ekf.set_state(state_at(qs[i], random_covariance(rng, 1e-2)));
    ekf.correct_mag(fields[i]);
    const Quat after = ekf.state().q_StoE;
    const Quat delta = correction_rotation(after, qs[i]);
    ASSERT_LE(inclination_angle(delta), 1e-12) << "q = " << test::describe(qs[i]);
    ASSERT_GT(heading_angle(delta), 1e-4) << "the correction must do something";
    const EulerZyx before_e = to_euler(qs[i]), after_e = to_euler(after);
    if (std::abs(before_e.pitch) < 80.0 * kDeg) {  // away from gimbal lock roll is well defined
      EXPECT_NEAR(after_e.pitch, before_e.pitch, 1e-12);
      EXPECT_NEAR(std::remainder(after_e.roll - before_e.roll, 2.0 * std::numbers::pi), 0.0, 1e-11);
    }
  }
}

/// Largest heading change of stage 1 (and inclination change of stage 2) in literal mode, over random
/// headings, with the sensor tilted by `tilt` about a random horizontal axis and measurements `error`
/// away from what q predicts (in tilt for stage 1, in heading for stage 2).
struct Leak {
  double stage1_heading = 0.0;
  double stage2_inclination = 0.0;
};

Leak literal_leak(double tilt, double error) {
  std::mt19937_64 rng(36);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  TwoStageEkf ekf(paper_params(Decoupling::kLiteral));
  const TwoStageEkfParams params = TwoStageEkfParams::paper();
  const Eigen::Matrix4d P = params.initial_covariance * Eigen::Matrix4d::Identity();
  Leak leak;
  for (int i = 0; i < 200; ++i) {
    const double azimuth = angle(rng);
    const Quat q =
        quat_mul<double>(about_axis(Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0), tilt),
                         about_axis(Eigen::Vector3d::UnitZ(), angle(rng)));
    ekf.set_state(state_at(q, P));
    ekf.correct_accel(perturbed_accel(q, error, rng));
    leak.stage1_heading =
        std::max(leak.stage1_heading, heading_angle(correction_rotation(ekf.state().q_StoE, q)));
    const Quat truth = quat_mul<double>(about_axis(Eigen::Vector3d::UnitZ(), error), q);
    ekf.set_state(state_at(q, P));
    ekf.correct_mag(rotation_matrix<double>(truth).transpose() *
                    test::magnetic_field_E(EarthFrame::kEnu, test::kDefaultDip));
    leak.stage2_inclination =
        std::max(leak.stage2_inclination, inclination_angle(correction_rotation(ekf.state().q_StoE, q)));
  }
  return leak;
}

void print_leak(const char* label, const Leak& leak) {
  std::cout << "literal leak " << label << " (max over 200 cases, deg): stage 1 heading change "
            << leak.stage1_heading / kDeg << ", stage 2 inclination change " << leak.stage2_inclination / kDeg
            << "\n";
}

// Measured (deg): measurement error 1°: stage 1 heading leak level 0.0039, tilted 60° 0.23; error 10°:
// level 0.39, tilted 2.27. Stage 2's inclination leak is 0 when level and 2.26 at 60° tilt (error 10°).
// So "exact when level" (filters.md) holds for stage 2 only. Stage 1 leaks heading even when level:
// its gain has a component along q itself (the third row of H₁ is 2q when level), and zeroing only that
// component's z part turns the heading. That leak is second order in the tilt error (×100 from 1° to
// 10°) while the tilted leak is first order (×10).
TEST(TwoStageEkfLiteral, StageOneLeaksHeadingToSecondOrderWhenLevelAndFirstOrderWhenTilted) {
  const Leak level_small = literal_leak(0.0, 1.0 * kDeg), level_large = literal_leak(0.0, 10.0 * kDeg);
  const Leak tilted_small = literal_leak(60.0 * kDeg, 1.0 * kDeg),
             tilted_large = literal_leak(60.0 * kDeg, 10.0 * kDeg);
  print_leak("level, error 1 deg", level_small);
  print_leak("level, error 10 deg", level_large);
  print_leak("tilted 60 deg, error 1 deg", tilted_small);
  print_leak("tilted 60 deg, error 10 deg", tilted_large);
  EXPECT_LT(level_small.stage1_heading, 0.05 * tilted_small.stage1_heading);
  EXPECT_LT(level_large.stage1_heading, 0.5 * tilted_large.stage1_heading);
  const double level_growth = level_large.stage1_heading / level_small.stage1_heading;
  const double tilted_growth = tilted_large.stage1_heading / tilted_small.stage1_heading;
  EXPECT_GT(level_growth, 50.0) << "second order: about 100";
  EXPECT_LT(tilted_growth, 20.0) << "first order: about 10";
}

TEST(TwoStageEkfLiteral, StageTwoKeepsInclinationWhenLevelButNotWhenTilted) {
  const Leak level = literal_leak(0.0, 10.0 * kDeg);
  const Leak tilted = literal_leak(60.0 * kDeg, 10.0 * kDeg);
  EXPECT_LE(level.stage2_inclination, 1e-12);
  EXPECT_GT(tilted.stage2_inclination, 0.5 * kDeg);
}

const Quat kTruth = test::check_truth();
const Quat kOffsetStart = test::check_offset_start();

class TwoStageEkfFrames : public ::testing::TestWithParam<EarthFrame> {};
INSTANTIATE_TEST_SUITE_P(Frames, TwoStageEkfFrames, ::testing::Values(EarthFrame::kEnu, EarthFrame::kNed),
                         test::frame_name);

TEST_P(TwoStageEkfFrames, FirstSampleInitialisesToTheTrueOrientation) {
  test::expect_initialises_to_truth<TwoStageEkf>(paper_params(Decoupling::kGeometric), GetParam());
}

// From 30° off, geometric mode is within 0.003° after 20 s; literal mode keeps a few degrees of tilt
// error after its first updates (the masked part of each correction is lost while P shrinks as if it
// had been applied) and needs about 60 s to reach 0.005°.
TEST_P(TwoStageEkfFrames, StaticSensorConvergesFromAnOffsetStart) {
  test::expect_static_convergence<TwoStageEkf>(paper_params(Decoupling::kGeometric), GetParam(), true, 20.0,
                                               1e-3);
  test::expect_static_convergence<TwoStageEkf>(paper_params(Decoupling::kLiteral), GetParam(), true, 60.0,
                                               1e-3);
}

TEST_P(TwoStageEkfFrames, AccelerometerOnlyConvergesExceptHeading) {
  const Quat end = test::expect_static_convergence<TwoStageEkf>(paper_params(Decoupling::kGeometric),
                                                                GetParam(), false, 20.0, 1e-3);
  // Nothing observes heading, and geometric stage 1 never turns it.
  EXPECT_NEAR(heading_angle(correction_rotation(end, kOffsetStart)), 0.0, 1e-9);
}

TEST(TwoStageEkf, StaysUnitNormOverALongNoisyRun) {
  test::expect_unit_norm_over_noisy_run<TwoStageEkf>(paper_params(Decoupling::kGeometric));
  test::expect_unit_norm_over_noisy_run<TwoStageEkf>(paper_params(Decoupling::kLiteral));
}

TEST(TwoStageEkf, RestoredSnapshotContinuesIdentically) {
  const test::SimulatedTrace trace = test::noisy_wobble_trace(10.0);
  const std::size_t split = 400;
  for (Decoupling decoupling : {Decoupling::kGeometric, Decoupling::kLiteral}) {
    TwoStageEkf unbroken(paper_params(decoupling));
    test::run_filter(unbroken, {trace.samples.begin(), trace.samples.begin() + split});
    const TwoStageEkfState snapshot = unbroken.state();
    const std::vector<Quat> expected =
        test::run_filter(unbroken, {trace.samples.begin() + split, trace.samples.end()});

    TwoStageEkf restored(paper_params(decoupling));
    restored.set_state(snapshot);
    const std::vector<Quat> actual =
        test::run_filter(restored, {trace.samples.begin() + split, trace.samples.end()});
    ASSERT_EQ(actual.size(), expected.size());
    for (std::size_t i = 0; i < actual.size(); ++i) {
      for (int c = 0; c < 4; ++c) ASSERT_EQ(actual[i](c), expected[i](c)) << "sample " << split + i;
    }
    for (int i = 0; i < 16; ++i) EXPECT_EQ(restored.state().P(i), unbroken.state().P(i));
    EXPECT_EQ(restored.state().last_stamp_ns, unbroken.state().last_stamp_ns);
  }
}

TEST(TwoStageEkf, NanMagnetometerRunsPredictAndStageOneOnly) {
  TwoStageEkf ekf(paper_params(Decoupling::kGeometric));
  ekf.update(test::static_sample(kTruth, EarthFrame::kEnu, 1'000'000));
  ImuSample s = test::static_sample(kTruth, EarthFrame::kEnu, 11'000'000);
  s.mag_S = Eigen::Vector3d(kNaN, 1.0, 1.0);
  ekf.update(s);
  EXPECT_FALSE(ekf.diagnostics().skipped);
  EXPECT_TRUE(ekf.diagnostics().accel_used);
  EXPECT_FALSE(ekf.diagnostics().mag_used);
  EXPECT_NEAR(ekf.diagnostics().dt, 0.01, 1e-15);
  EXPECT_EQ(ekf.diagnostics().r2_trace, 0.0);

  ekf.update(test::static_sample(kTruth, EarthFrame::kEnu, 21'000'000));
  EXPECT_TRUE(ekf.diagnostics().accel_used);
  EXPECT_TRUE(ekf.diagnostics().mag_used);
}

TEST(TwoStageEkf, SkipsStampsThatDoNotIncreaseAndLeavesTheStateAlone) {
  TwoStageEkf ekf(paper_params(Decoupling::kGeometric));
  ekf.update(test::static_sample(kTruth, EarthFrame::kEnu, 5'000'000));
  ImuSample moving = test::static_sample(kOffsetStart, EarthFrame::kEnu, 5'000'000);
  moving.gyr_S = Eigen::Vector3d(1.0, -2.0, 0.5);
  const TwoStageEkfState before = ekf.state();
  for (std::int64_t stamp : {5'000'000, 4'999'999, 0}) {
    moving.stamp_ns = stamp;
    ekf.update(moving);
    EXPECT_TRUE(ekf.diagnostics().skipped) << "stamp " << stamp;
    EXPECT_FALSE(ekf.diagnostics().accel_used);
    EXPECT_FALSE(ekf.diagnostics().mag_used);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(ekf.state().q_StoE(c), before.q_StoE(c));
    EXPECT_EQ(ekf.state().last_stamp_ns, before.last_stamp_ns);
  }
  moving.stamp_ns = 5'000'001;
  ekf.update(moving);
  EXPECT_FALSE(ekf.diagnostics().skipped);
}

TEST(TwoStageEkf, SampleWithoutAccelerometerDoesNotInitialise) {
  TwoStageEkf ekf(paper_params(Decoupling::kGeometric));
  ImuSample s = test::static_sample(kTruth, EarthFrame::kEnu, 1000);
  s.acc_S = Eigen::Vector3d::Zero();
  ekf.update(s);
  EXPECT_TRUE(ekf.diagnostics().skipped);
  EXPECT_FALSE(ekf.state().initialised);
}

struct AccelerationCase {
  double amplitude_g;
  double freq_hz;
  std::uint64_t seed;
};

/// RMS tilt error (rad) of the two-stage EKF with k_a over 5 s of horizontal oscillating acceleration
/// and the 5 s after, on a slowly wobbling noisy trace.
double tilt_error_under_acceleration(const AccelerationCase& c, double k_a) {
  test::MotionSpec spec;
  spec.trajectory = test::wobble(from_euler({10.0 * kDeg, -5.0 * kDeg, 40.0 * kDeg}),
                                 Eigen::Vector3d(0.3, 0.2, 0.5), Eigen::Vector3d(0.2, 0.15, 0.1));
  spec.duration_s = 30.0;
  spec.seed = c.seed;
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  spec.accel_stretches = {
      {20.0, 25.0, c.amplitude_g * kStandardGravity * Eigen::Vector3d(0.8, 0.6, 0.0), c.freq_hz}};
  const test::SimulatedTrace trace = test::simulate(spec);
  TwoStageEkfParams params = paper_params(Decoupling::kGeometric);
  params.gyro_noise = 0.005;
  params.accel_noise = 0.05;
  params.mag_noise = 0.05;
  params.k_a = k_a;
  TwoStageEkf ekf(params);
  const std::vector<Quat> out = test::run_filter(ekf, trace.samples);
  return test::error_stats(out, trace.truth, 2000, 3000, test::inclination_error).rms;
}

// Measured RMS tilt error in degrees, fixed R₁ (k_a = 0) vs adaptive (k_a = 1), seeds 1/2: 0.5 g at
// 0.5 Hz 0.97/0.20 and 0.86/0.12; 0.7 g at 0.5 Hz 1.26/0.18 and 1.15/0.12; 1 g at 0.5 Hz 1.61/0.17 and
// 1.50/0.11; 1 g at 1 Hz 0.52/0.17 and 0.49/0.11. Faster oscillations average out inside the fixed
// filter's own time constant (0.5 g at 2 Hz: ratio only 1.1-1.5), so they are not asserted.
TEST(TwoStageEkf, AdaptiveAccelCovarianceKeepsTiltUnderLinearAcceleration) {
  for (const AccelerationCase& c :
       {AccelerationCase{0.5, 0.5, 1}, AccelerationCase{0.5, 0.5, 2}, AccelerationCase{0.5, 0.5, 3},
        AccelerationCase{0.7, 0.5, 1}, AccelerationCase{1.0, 0.5, 2}, AccelerationCase{1.0, 1.0, 1},
        AccelerationCase{1.0, 1.0, 3}}) {
    const double fixed = tilt_error_under_acceleration(c, 0.0);
    const double adaptive = tilt_error_under_acceleration(c, 1.0);
    std::cout << "tilt RMS under " << c.amplitude_g << " g at " << c.freq_hz << " Hz (seed " << c.seed
              << "): fixed R1 " << fixed / kDeg << " deg, adaptive R1 " << adaptive / kDeg << " deg, ratio "
              << fixed / adaptive << "\n";
    EXPECT_GT(fixed, 2.5 * adaptive) << c.amplitude_g << " g at " << c.freq_hz << " Hz, seed " << c.seed;
    EXPECT_LT(adaptive, 0.3 * kDeg);
  }
}

}  // namespace
}  // namespace mocap::filters
