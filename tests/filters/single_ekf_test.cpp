// SPDX-License-Identifier: MIT
// The single 6×4 EKF the paper compares against: initialisation, static convergence in both earth frames,
// unit norm, and the state round trip.
#include "mocap/filters/single_ekf.hpp"

#include <gtest/gtest.h>

#include "filter_checks.hpp"

namespace mocap::filters {
namespace {

SingleEkfParams explicit_params() {
  SingleEkfParams p;
  p.gyro_noise = 0.01;
  p.accel_noise = 0.05;
  p.k_a = 1.0;
  p.mag_noise = 0.05;
  p.gravity = kStandardGravity;
  p.initial_covariance = 1e-2;
  return p;
}

class SingleEkfFrames : public ::testing::TestWithParam<EarthFrame> {};
INSTANTIATE_TEST_SUITE_P(Frames, SingleEkfFrames, ::testing::Values(EarthFrame::kEnu, EarthFrame::kNed),
                         test::frame_name);

TEST_P(SingleEkfFrames, FirstSampleInitialisesToTheTrueOrientation) {
  test::expect_initialises_to_truth<SingleEkf>(explicit_params(), GetParam());
}

TEST_P(SingleEkfFrames, StaticSensorConvergesFromAnOffsetStart) {
  test::expect_static_convergence<SingleEkf>(explicit_params(), GetParam(), true, 20.0, 1e-3);
}

TEST_P(SingleEkfFrames, AccelerometerOnlyConvergesExceptHeading) {
  test::expect_static_convergence<SingleEkf>(explicit_params(), GetParam(), false, 20.0, 1e-3);
}

TEST(SingleEkf, StaysUnitNormOverALongNoisyRun) {
  test::expect_unit_norm_over_noisy_run<SingleEkf>(explicit_params());
}

TEST(SingleEkf, RestoredSnapshotContinuesIdentically) {
  const test::SimulatedTrace trace = test::noisy_wobble_trace(10.0);
  const std::size_t split = 400;
  SingleEkf unbroken(explicit_params());
  test::run_filter(unbroken, {trace.samples.begin(), trace.samples.begin() + split});
  const SingleEkfState snapshot = unbroken.state();
  const std::vector<Quat> expected =
      test::run_filter(unbroken, {trace.samples.begin() + split, trace.samples.end()});
  SingleEkf restored(explicit_params());
  restored.set_state(snapshot);
  const std::vector<Quat> actual =
      test::run_filter(restored, {trace.samples.begin() + split, trace.samples.end()});
  for (std::size_t i = 0; i < actual.size(); ++i) {
    for (int c = 0; c < 4; ++c) ASSERT_EQ(actual[i](c), expected[i](c)) << "sample " << split + i;
  }
}

}  // namespace
}  // namespace mocap::filters
