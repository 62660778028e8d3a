// SPDX-License-Identifier: MIT
// TwoStageEkf in literal mode against the dense transcription of the paper in tests/reference, on a
// noisy simulated trace with linear acceleration and a stretch without magnetometer.
#include "two_stage_ekf_reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <limits>

#include "filter_checks.hpp"
#include "mocap/filters/two_stage_ekf.hpp"
#include "quat_matchers.hpp"

namespace mocap::filters {
namespace {

TEST(TwoStageEkfReference, LiteralModeMatchesTheDenseTranscription) {
  TwoStageEkfParams params = TwoStageEkfParams::paper();
  params.decoupling = Decoupling::kLiteral;
  params.earth_frame = EarthFrame::kEnu;
  params.gyro_noise = 0.01;
  params.accel_noise = 0.05;
  params.k_a = 1.0;
  params.mag_noise = 0.05;
  params.gravity = kStandardGravity;
  params.initial_covariance = 1e-2;
  test::SimulatedTrace trace = test::noisy_wobble_trace(20.0);
  for (std::size_t i = 800; i < 1000; ++i)
    trace.samples[i].mag_S.setConstant(std::numeric_limits<double>::quiet_NaN());

  TwoStageEkf ekf(params);
  ekf.update(trace.samples.front());
  reference::TwoStageEkfReference ref(
      {params.gyro_noise, params.accel_noise, params.k_a, params.mag_noise, params.gravity},
      ekf.state().q_StoE, ekf.state().P);
  double worst = 0.0;
  for (std::size_t i = 1; i < trace.samples.size(); ++i) {
    const ImuSample& s = trace.samples[i];
    ekf.update(s);
    ref.step(s.gyr_S, s.acc_S, s.mag_S,
             1e-9 * static_cast<double>(s.stamp_ns - trace.samples[i - 1].stamp_ns));
    const double angle = test::rotation_angle(ekf.state().q_StoE, Quat(ref.q()));
    worst = std::max(worst, angle);
    ASSERT_LE(angle, 1e-9) << "sample " << i;
    ASSERT_LE((ekf.state().P - ref.P()).cwiseAbs().maxCoeff(), 1e-12) << "sample " << i;
  }
  std::cout << "largest difference from the reference: " << worst << " rad\n";
}

}  // namespace
}  // namespace mocap::filters
