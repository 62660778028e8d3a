// SPDX-License-Identifier: MIT
// The Madgwick baseline: initialisation, static convergence in both earth frames, unit norm.
#include "mocap/filters/madgwick.hpp"

#include <gtest/gtest.h>

#include "filter_checks.hpp"

namespace mocap::filters {
namespace {

MadgwickParams explicit_params() {
  MadgwickParams p;
  p.beta = 0.1;
  return p;
}

// The normalised gradient step moves q by β·dt every sample, even at the optimum, so a static sensor
// ends up dithering about the truth by about β·dt = 1e-3 rad rather than settling.
constexpr double kDitherTolerance = 2e-3;

class MadgwickFrames : public ::testing::TestWithParam<EarthFrame> {};
INSTANTIATE_TEST_SUITE_P(Frames, MadgwickFrames, ::testing::Values(EarthFrame::kEnu, EarthFrame::kNed),
                         test::frame_name);

TEST_P(MadgwickFrames, FirstSampleInitialisesToTheTrueOrientation) {
  test::expect_initialises_to_truth<Madgwick>(explicit_params(), GetParam());
}

TEST_P(MadgwickFrames, StaticSensorConvergesFromAnOffsetStart) {
  test::expect_static_convergence<Madgwick>(explicit_params(), GetParam(), true, 30.0, kDitherTolerance);
}

TEST_P(MadgwickFrames, AccelerometerOnlyConvergesExceptHeading) {
  test::expect_static_convergence<Madgwick>(explicit_params(), GetParam(), false, 30.0, kDitherTolerance);
}

TEST(Madgwick, StaysUnitNormOverALongNoisyRun) {
  test::expect_unit_norm_over_noisy_run<Madgwick>(explicit_params());
}

TEST(Madgwick, ZeroBetaIntegratesTheGyroAlone) {
  // With β = 0 the filter is pure first-order gyro integration, normalize(q + dt/2·q ⊗ ω): each step
  // turns by 2·atan(θ/2) ≈ θ − θ³/12 instead of θ = ‖ω‖·dt, an error that adds up over the steps.
  MadgwickParams p = explicit_params();
  p.beta = 0.0;
  Madgwick filter(p);
  const Quat start = test::check_truth();
  test::MotionSpec spec;
  spec.trajectory = [start](double t) {
    return Quat(quat_mul<double>(quat_from_rotation_vector(Eigen::Vector3d(0.0, 0.0, 0.5 * t)), start));
  };
  spec.duration_s = 1.0;
  const test::SimulatedTrace trace = test::simulate(spec);
  const std::vector<Quat> out = test::run_filter(filter, trace.samples);
  const double theta = 0.5 / spec.rate_hz;
  const double predicted = static_cast<double>(trace.samples.size() - 1) * theta * theta * theta / 12.0;
  EXPECT_NEAR(test::rotation_angle(out.back(), trace.truth.back()), predicted, 0.02 * predicted);
}

}  // namespace
}  // namespace mocap::filters
