// SPDX-License-Identifier: MIT
// A small deterministic IMU simulator for tests and benchmarks: readings generated from an analytic
// orientation trajectory, so that every filter output can be compared with a known truth.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::test {

using filters::EarthFrame;
using filters::ImuSample;
using filters::Quat;

/// q_StoE as a function of time (s).
using Trajectory = std::function<Quat(double)>;

/// The sensor at rest in orientation q.
Trajectory static_pose(const Quat& q);
/// q0 turned, in the sensor frame, by a rotation vector whose component i is
/// amplitude_rad(i)·sin(2π·freq_hz(i)·t): smooth motion about all axes with a body rate that is easy to
/// bound.
Trajectory wobble(const Quat& q0, const Eigen::Vector3d& amplitude_rad, const Eigen::Vector3d& freq_hz);

/// Linear acceleration (earth frame) a(t) = amplitude_E · sin(2π·freq_hz·(t − start_s) + phase_rad) for
/// start_s ≤ t < end_s.
struct AccelStretch {
  double start_s = 0.0;
  double end_s = 0.0;
  Eigen::Vector3d amplitude_E = Eigen::Vector3d::Zero();  ///< m/s²
  double freq_hz = 1.0;
  /// 0: the velocity swings between 0 and 2·|a|/ω, so the sensor drifts off; π/2: it swings about 0, as
  /// in back-and-forth motion.
  double phase_rad = 0.0;
};

inline constexpr double kDefaultDip = 1.0;  ///< rad (57°), roughly central Europe

struct MotionSpec {
  Trajectory trajectory = static_pose(Quat(1.0, 0.0, 0.0, 0.0));
  EarthFrame frame = EarthFrame::kEnu;
  double rate_hz = 100.0;
  double duration_s = 10.0;
  std::int64_t start_stamp_ns = 1'000'000'000;
  double gravity = filters::kStandardGravity;  ///< m/s²
  double dip_rad = kDefaultDip;  ///< magnetic inclination; > 0: the field points below the horizon
  double mag_norm = 50.0;        ///< µT; only the direction matters to the filters
  bool with_mag = true;          ///< false: mag_S is NaN (6D samples)
  std::vector<AccelStretch> accel_stretches;
  double gyro_noise = 0.0;                              ///< rad/s, white, per axis
  double accel_noise = 0.0;                             ///< m/s², white, per axis
  double mag_noise = 0.0;                               ///< µT, white, per axis
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< rad/s, constant
  std::uint64_t seed = 42;
};

struct SimulatedTrace {
  std::vector<ImuSample> samples;
  std::vector<Quat> truth;  ///< q_StoE at each sample's stamp
};

/// Samples at rate_hz over duration_s. The gyro reads the constant body rate that turns the previous
/// true orientation into the current one over one sample interval, so integrating it reproduces the
/// trajectory up to the filters' own discretisation error.
SimulatedTrace simulate(const MotionSpec& spec);

/// Unit magnetic field in earth coordinates: north, tilted down by dip_rad.
Eigen::Vector3d magnetic_field_E(EarthFrame frame, double dip_rad);

/// One noise-free sample of a sensor at rest in orientation q (mag NaN unless with_mag).
ImuSample static_sample(const Quat& q_StoE, EarthFrame frame, std::int64_t stamp_ns, bool with_mag = true,
                        double dip_rad = kDefaultDip);

}  // namespace mocap::test
