// SPDX-License-Identifier: MIT
#include "mocap/clients/simulated_motion.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "mocap/filters/quaternion.hpp"

namespace mocap::test {

namespace {

using filters::quat_conj;
using filters::quat_from_rotation_vector;
using filters::quat_mul;
using filters::rotation_matrix;
using filters::rotation_vector;

Eigen::Vector3d linear_acceleration_E(const MotionSpec& spec, double t) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (const AccelStretch& s : spec.accel_stretches) {
    if (t >= s.start_s && t < s.end_s)
      a += std::sin(2.0 * std::numbers::pi * s.freq_hz * (t - s.start_s) + s.phase_rad) * s.amplitude_E;
  }
  return a;
}

}  // namespace

Trajectory static_pose(const Quat& q) {
  const Quat n = q.normalized();
  return [n](double) { return n; };
}

Trajectory wobble(const Quat& q0, const Eigen::Vector3d& amplitude_rad, const Eigen::Vector3d& freq_hz) {
  const Quat n = q0.normalized();
  return [n, amplitude_rad, freq_hz](double t) {
    const Eigen::Vector3d phase = (2.0 * std::numbers::pi * t) * freq_hz;
    const Eigen::Vector3d rotvec = amplitude_rad.cwiseProduct(phase.array().sin().matrix());
    return Quat(quat_mul<double>(n, quat_from_rotation_vector(rotvec)));
  };
}

Eigen::Vector3d magnetic_field_E(EarthFrame frame, double dip_rad) {
  return std::cos(dip_rad) * filters::north_axis(frame) - std::sin(dip_rad) * filters::up_axis(frame);
}

ImuSample static_sample(const Quat& q_StoE, EarthFrame frame, std::int64_t stamp_ns, bool with_mag,
                        double dip_rad) {
  const Eigen::Matrix3d c_t = rotation_matrix<double>(q_StoE.normalized()).transpose();
  ImuSample s;
  s.stamp_ns = stamp_ns;
  s.acc_S = c_t * (filters::kStandardGravity * filters::up_axis(frame));
  if (with_mag) s.mag_S = c_t * magnetic_field_E(frame, dip_rad);
  return s;
}

SimulatedTrace simulate(const MotionSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal;
  const auto noise = [&](double sigma) {
    // One draw after another, z first: the order g++ evaluated the constructor's arguments in (the
    // language leaves it open; clang goes left to right), so every compiler simulates the same noise.
    const double z = normal(rng), y = normal(rng), x = normal(rng);
    return Eigen::Vector3d(sigma * x, sigma * y, sigma * z);
  };
  const double dt = 1.0 / spec.rate_hz;
  const auto count = static_cast<std::size_t>(std::llround(spec.duration_s * spec.rate_hz));
  const Eigen::Vector3d up = filters::up_axis(spec.frame);
  const Eigen::Vector3d m_E = spec.mag_norm * magnetic_field_E(spec.frame, spec.dip_rad);

  SimulatedTrace trace;
  trace.samples.reserve(count);
  trace.truth.reserve(count);
  Quat previous = spec.trajectory(-dt);
  for (std::size_t k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Quat q = spec.trajectory(t);
    const Eigen::Matrix3d c_t = rotation_matrix<double>(q).transpose();
    ImuSample s;
    s.stamp_ns = spec.start_stamp_ns + std::llround(t * 1e9);
    // Body rate in the sensor frame: q_k = q_{k−1} ⊗ exp(ω·dt).
    s.gyr_S = rotation_vector(quat_mul<double>(quat_conj<double>(previous), q)) / dt + spec.gyro_bias +
              noise(spec.gyro_noise);
    s.acc_S = c_t * (spec.gravity * up + linear_acceleration_E(spec, t)) + noise(spec.accel_noise);
    if (spec.with_mag) s.mag_S = c_t * m_E + noise(spec.mag_noise);
    trace.samples.push_back(s);
    trace.truth.push_back(q);
    previous = q;
  }
  return trace;
}

}  // namespace mocap::test
