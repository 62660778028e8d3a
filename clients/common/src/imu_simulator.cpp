// SPDX-License-Identifier: MIT
#include "mocap/clients/imu_simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "mocap/filters/quaternion.hpp"

namespace mocap::clients {
namespace {

using filters::Quat;

Eigen::Vector3d gaussian3(std::mt19937_64& rng, double sigma) {
  if (sigma == 0.0) return Eigen::Vector3d::Zero();
  std::normal_distribution<double> n(0.0, sigma);
  const double x = n(rng), y = n(rng), z = n(rng);
  return {x, y, z};
}

/// Uniformly distributed rotation: a normalised 4-D Gaussian.
Quat random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q;
  for (int i = 0; i < 4; ++i) q(i) = n(rng);
  return filters::canonical(q.normalized());
}

// Separate streams: the mountings stay the same when noise is switched off.
constexpr std::uint64_t kNoiseStream = 0x9e3779b97f4a7c15ULL;

}  // namespace

ImuSimulator::ImuSimulator(const BodyMotion& body,
                           const std::vector<std::pair<std::string, std::size_t>>& sensors,
                           const ImuSimulatorParams& params)
    : body_(body),
      params_(params),
      disturbed_segment_(BodyMotion::segment_count()),
      rng_(params.seed ^ kNoiseStream) {
  if (!(params_.rate_hz > 0.0)) throw std::invalid_argument("rate must be positive");
  if (!params_.mag_disturbance_segment.empty()) {
    const auto index = BodyMotion::segment_index(params_.mag_disturbance_segment);
    if (!index) throw std::invalid_argument("no segment '" + params_.mag_disturbance_segment + "'");
    disturbed_segment_ = *index;
  }
  std::mt19937_64 mounting_rng(params_.seed);
  for (const auto& [id, segment] : sensors) {
    if (segment >= BodyMotion::segment_count()) {
      throw std::invalid_argument("sensor " + id + ": segment index out of range");
    }
    sensors_.push_back({id, segment, random_rotation(mounting_rng), 0.5 * body_.bone_Seg(segment)});
    bias_const_.push_back(gaussian3(rng_, params_.noise.gyro_bias));
    bias_wander_.push_back(gaussian3(rng_, params_.noise.gyro_bias_wander));
  }
}

Eigen::Vector3d ImuSimulator::mag_field_E() const {
  const double dip = params_.mag_dip_rad;
  return params_.mag_strength * Eigen::Vector3d(0.0, std::cos(dip), -std::sin(dip));
}

Eigen::Vector3d ImuSimulator::mag_disturbance_E(double t_s) const {
  const double t = t_s - std::floor(t_s / BodyMotion::kLoopSeconds) * BodyMotion::kLoopSeconds;
  const double u = (t - 26.0) / 2.0;
  return params_.mag_disturbance_strength * std::exp(-0.5 * u * u) * Eigen::Vector3d::UnitX();
}

SimulatedTick ImuSimulator::next() {
  const ImuNoise& noise = params_.noise;
  const double dt = 1.0 / params_.rate_hz;
  SimulatedTick tick;
  tick.index = tick_++;
  tick.t_s = static_cast<double>(tick.index) * dt;
  tick.truth = body_.motion(tick.t_s);
  // The interval the readings average: [t − dt, t], its start the previous tick's truth.
  if (interval_start_.empty()) interval_start_ = body_.motion(tick.t_s - dt);
  const std::vector<SegmentMotion> middle = body_.motion(tick.t_s - 0.5 * dt);
  const std::array<const std::vector<SegmentMotion>*, 3> at = {&interval_start_, &middle, &tick.truth};
  const std::array<double, 3> at_s = {tick.t_s - dt, tick.t_s - 0.5 * dt, tick.t_s};
  const auto nominal_ns = params_.start_stamp_ns + std::llround(tick.t_s * 1e9);
  const Eigen::Vector3d up = filters::up_axis(filters::EarthFrame::kEnu);
  // First-order Gauss–Markov step that keeps the stationary σ of the wandering bias.
  const double phi = std::exp(-dt / noise.gyro_bias_tau_s);
  const double wander_step = noise.gyro_bias_wander * std::sqrt(1.0 - phi * phi);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    const SimulatedSensor& s = sensors_[i];
    // Specific force and field in the sensor frame at the interval's start, middle and end; Simpson's rule
    // takes their mean over it.
    Eigen::Vector3d mean_acc_S = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean_field_S = Eigen::Vector3d::Zero();
    std::array<Quat, 3> q_StoE;
    for (std::size_t k = 0; k < 3; ++k) {
      const SegmentMotion& m = (*at[k])[s.segment];
      q_StoE[k] = filters::quat_mul(m.pose.q_SegToE, s.q_StoSeg);
      const Eigen::Matrix3d c_EtoS = filters::rotation_matrix(q_StoE[k]).transpose();
      Eigen::Vector3d field_E = mag_field_E();
      if (s.segment == disturbed_segment_) field_E += mag_disturbance_E(at_s[k]);
      const double weight = k == 1 ? 4.0 / 6.0 : 1.0 / 6.0;
      mean_acc_S += weight * (c_EtoS * (m.point_acceleration_E(s.r_Seg) + params_.gravity * up));
      mean_field_S += weight * (c_EtoS * field_E);
    }

    filters::ImuSample sample;
    // The turn over the interval divided by its length: the rate a gyro that integrates reports.
    sample.gyr_S =
        filters::rotation_vector(filters::quat_mul(filters::quat_conj(q_StoE[0]), q_StoE[2])) / dt +
        bias_const_[i] + bias_wander_[i] + gaussian3(rng_, noise.gyro_noise);
    sample.acc_S = mean_acc_S + gaussian3(rng_, noise.accel_noise);
    sample.mag_S = mean_field_S + gaussian3(rng_, noise.mag_noise);
    const double delay_s = std::min(std::abs(noise.stamp_jitter_s * unit(rng_)), dt / 3.0);
    sample.stamp_ns = nominal_ns + std::llround(delay_s * 1e9);
    tick.samples.push_back(sample);
    bias_wander_[i] = phi * bias_wander_[i] + gaussian3(rng_, wander_step);
  }
  interval_start_ = tick.truth;
  return tick;
}

}  // namespace mocap::clients
