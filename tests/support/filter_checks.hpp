// SPDX-License-Identifier: MIT
// Checks every concrete filter must pass (TwoStageEkf, SingleEkf, Madgwick), written once: initialisation
// from the first sample, static convergence from an offset start, and unit norm over a long noisy run.
// Filter is constructed from Params, which has an earth_frame field.
#pragma once

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "filter_runs.hpp"
#include "mocap/clients/simulated_motion.hpp"
#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"
#include "quat_matchers.hpp"

namespace mocap::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;

/// A generic true orientation: no axis aligned, well away from gimbal lock.
inline Quat check_truth() { return filters::from_euler({20.0 * kDeg, -35.0 * kDeg, 120.0 * kDeg}); }

/// 30° away from check_truth() about an oblique earth axis: wrong in tilt and heading.
inline Quat check_offset_start() {
  return filters::quat_mul<double>(
      filters::quat_from_rotation_vector(30.0 * kDeg * Eigen::Vector3d(1.0, 2.0, 3.0).normalized()),
      check_truth());
}

inline SimulatedTrace static_trace(const Quat& truth, EarthFrame frame, bool with_mag, double seconds) {
  MotionSpec spec;
  spec.trajectory = static_pose(truth);
  spec.frame = frame;
  spec.with_mag = with_mag;
  spec.duration_s = seconds;
  return simulate(spec);
}

/// Motion about every axis with noise, bias and an acceleration stretch: a hard trace for invariants.
inline SimulatedTrace noisy_wobble_trace(double seconds) {
  MotionSpec spec;
  spec.trajectory = wobble(check_truth(), Eigen::Vector3d(0.8, 0.5, 1.5), Eigen::Vector3d(0.3, 0.21, 0.13));
  spec.duration_s = seconds;
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.2;
  spec.mag_noise = 1.0;
  spec.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  spec.accel_stretches = {{0.3 * seconds, 0.4 * seconds, Eigen::Vector3d(6.0, -4.0, 3.0), 0.7}};
  return simulate(spec);
}

/// The first sample sets the true orientation (only the tilt without magnetometer).
template <class Filter, class Params>
void expect_initialises_to_truth(Params params, EarthFrame frame) {
  params.earth_frame = frame;
  for (const Quat& q : random_unit_quats(100, 41)) {
    for (bool with_mag : {true, false}) {
      Filter filter(params);
      filter.update(static_sample(q, frame, 1000, with_mag));
      ASSERT_TRUE(filter.state().initialised);
      EXPECT_EQ(filter.state().last_stamp_ns, 1000);
      if (with_mag) {
        ASSERT_QUAT_NEAR(filter.state().q_StoE, q, 1e-12);
      } else {
        ASSERT_QUAT_NEAR_EXCEPT_HEADING(filter.state().q_StoE, q, 1e-12);
      }
    }
  }
}

/// From check_offset_start(), a static sensor ends within tol_rad of the truth after `seconds` (only in
/// tilt without magnetometer). Returns the final orientation for further checks.
template <class Filter, class Params>
Quat expect_static_convergence(Params params, EarthFrame frame, bool with_mag, double seconds,
                               double tol_rad) {
  params.earth_frame = frame;
  const SimulatedTrace trace = static_trace(check_truth(), frame, with_mag, seconds);
  Filter filter(params);
  initialise_at(filter, trace.samples.front(), check_offset_start());
  EXPECT_GT(rotation_angle(filter.state().q_StoE, check_truth()), 29.0 * kDeg);
  const std::vector<Quat> out = run_filter(filter, {trace.samples.begin() + 1, trace.samples.end()});
  if (with_mag) {
    EXPECT_QUAT_NEAR(out.back(), check_truth(), tol_rad);
  } else {
    EXPECT_QUAT_NEAR_EXCEPT_HEADING(out.back(), check_truth(), tol_rad);
  }
  return out.back();
}

template <class Filter, class Params>
void expect_unit_norm_over_noisy_run(const Params& params) {
  Filter filter(params);
  for (const ImuSample& s : noisy_wobble_trace(300.0).samples) {
    filter.update(s);
    ASSERT_NEAR(filter.state().q_StoE.norm(), 1.0, 1e-12) << "at stamp " << s.stamp_ns;
  }
}

}  // namespace mocap::test
