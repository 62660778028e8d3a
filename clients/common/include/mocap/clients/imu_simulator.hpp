// SPDX-License-Identifier: MIT
// IMUs strapped to the scripted actor (body_motion.hpp): per sensor a random mounting rotation, and per
// tick the gyroscope, accelerometer and magnetometer readings that follow from the actor's forward
// kinematics, with noise, biases and timestamp jitter. Deterministic for a given seed. Pure math.
//
// Models (sensor frame S, segment frame Seg, earth ENU E; q_StoE = q_SegToE ⊗ q_StoSeg). Each reading is
// the mean over the tick's interval [t − dt, t], as an IMU that integrates or low-passes internally reports
// it (and as the filters and the foot tracker take their readings):
//   gyro  = the sensor's turn over the interval / dt + b_const + b_wander(t) + white noise; b_wander is a
//           first-order Gauss–Markov process, so it wanders slowly but stays bounded over long runs;
//   accel = mean of C(q_StoE)ᵀ (a_E(mount point) + g·up) (Simpson's rule) + white noise: specific force,
//           +g along up at rest;
//   mag   = mean of C(q_StoE)ᵀ (m_E + d_E) + white noise, m_E of the given strength and dip along north, d_E
//           a disturbance near one segment (optional);
//   stamp = nominal tick time + a positive delay (jitter) below a third of the period, so stamps stay in
//           order; the reading itself belongs to the nominal instant, as with samples stamped on arrival.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "mocap/clients/body_motion.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::clients {

/// Sensor errors; all standard deviations are per axis and per sample.
struct ImuNoise {
  double gyro_noise = 0.005;        ///< rad/s, white
  double gyro_bias = 0.01;          ///< rad/s, σ of the constant bias drawn per sensor
  double gyro_bias_wander = 0.002;  ///< rad/s, stationary σ of the wandering part of the bias
  double gyro_bias_tau_s = 300.0;   ///< s, correlation time of the wandering part
  double accel_noise = 0.05;        ///< m/s², white
  double mag_noise = 0.5;           ///< µT, white
  double stamp_jitter_s = 2e-4;     ///< s, σ of the stamp delay (|N(0, σ)|, clipped)

  /// Every term zero: readings are the exact kinematics.
  [[nodiscard]] static ImuNoise none() { return {0.0, 0.0, 0.0, 300.0, 0.0, 0.0, 0.0}; }
};

struct ImuSimulatorParams {
  double rate_hz = 100.0;  ///< ticks per second, one sample per sensor per tick
  std::uint64_t seed = 1;  ///< mountings and noise; the mountings do not depend on `noise`
  ImuNoise noise;
  double gravity = filters::kStandardGravity;            ///< m/s²
  double mag_strength = 49.0;                            ///< µT
  double mag_dip_rad = 67.0 * std::numbers::pi / 180.0;  ///< inclination, > 0: below the horizon
  /// Segment whose sensor sees a magnetic disturbance (a ferrous object passing by); empty: none.
  std::string mag_disturbance_segment;
  double mag_disturbance_strength = 30.0;       ///< µT, at its peak, pointing east
  std::int64_t start_stamp_ns = 1'000'000'000;  ///< stamp of tick 0
};

struct SimulatedSensor {
  std::string sensor_id;
  std::size_t segment = 0;                          ///< index into kBodySegmentNames
  filters::Quat q_StoSeg{1.0, 0.0, 0.0, 0.0};       ///< mounting: sensor → segment, uniformly random
  Eigen::Vector3d r_Seg = Eigen::Vector3d::Zero();  ///< mount point: the bone's midpoint, segment frame, m
};

/// One tick: a sample per sensor (in sensors() order) and the truth of every segment.
struct SimulatedTick {
  std::uint64_t index = 0;
  double t_s = 0.0;  ///< nominal time since the start
  std::vector<filters::ImuSample> samples;
  std::vector<SegmentMotion> truth;  ///< indexed like kBodySegmentNames
};

class ImuSimulator {
 public:
  /// One sensor per (sensor_id, segment index) pair. Throws std::invalid_argument on a bad segment index
  /// or mag_disturbance_segment, or a non-positive rate.
  ImuSimulator(const BodyMotion& body, const std::vector<std::pair<std::string, std::size_t>>& sensors,
               const ImuSimulatorParams& params = {});

  [[nodiscard]] const std::vector<SimulatedSensor>& sensors() const { return sensors_; }
  [[nodiscard]] const ImuSimulatorParams& params() const { return params_; }
  /// Reference field m_E (µT), without disturbance.
  [[nodiscard]] Eigen::Vector3d mag_field_E() const;
  /// Disturbance field (µT, earth frame) at the disturbed segment at `t_s`: a Gaussian pulse in time,
  /// centred in every loop's arm raises (26 s, σ 2 s), as if the arm passed a steel cabinet.
  [[nodiscard]] Eigen::Vector3d mag_disturbance_E(double t_s) const;

  /// Simulates the next tick; the first call gives tick 0 at t = 0.
  [[nodiscard]] SimulatedTick next();

 private:
  const BodyMotion& body_;
  ImuSimulatorParams params_;
  std::vector<SimulatedSensor> sensors_;
  std::vector<Eigen::Vector3d> bias_const_;
  std::vector<Eigen::Vector3d> bias_wander_;
  std::size_t disturbed_segment_;
  std::mt19937_64 rng_;
  std::uint64_t tick_ = 0;
  std::vector<SegmentMotion> interval_start_;  ///< the truth at the start of the next tick's interval
};

}  // namespace mocap::clients
