// SPDX-License-Identifier: MIT
#include "mocap/filters/foot_tracker.hpp"

#include <cmath>

namespace mocap::filters {

bool FootTracker::still(const Motion& motion, double gyro_limit, double accel_limit) const {
  return motion.rate_rad_s < gyro_limit && motion.specific_force_m_s2 < accel_limit &&
         motion.linear_m_s2 < params_.accel_linear_m_s2;
}

void FootTracker::begin_stance() {
  state_.stance = true;
  // The velocity should be zero now. Its error grew over the swing; taken as linear from zero at lift-off,
  // the position error it left is half of it times the swing's length, up to the first still sample, from
  // which on the position was held.
  if (state_.swing_valid) {
    state_.p_E -= 0.5 * (state_.swing_s - state_.still_s) * state_.v_E;
  }
  state_.landing_dp_E.setZero();
  state_.v_E.setZero();
  state_.swing_s = 0.0;
  state_.swing_valid = true;
}

bool FootTracker::integrate(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE,
                            double dt, Eigen::Vector3d& p_E, Eigen::Vector3d& v_E) const {
  if (acc_S.cwiseAbs().maxCoeff() > params_.accel_limit_m_s2) return false;
  // The reading is the mean over the interval before the stamp: it stands at the interval's middle, half
  // the gyro's turn before q_StoE (a swinging foot turns 0.05 rad in half a sample of 100 Hz, and 0.05 rad
  // of a 50 m/s² specific force is 2.5 m/s²). Its specific force there, in the earth frame, minus
  // gravity's (+g along up at rest) is the acceleration.
  const Quat q_middle = quat_mul(q_StoE, quat_from_rotation_vector(Eigen::Vector3d(-0.5 * dt * gyr_S)));
  const Eigen::Vector3d a_E = rotate(q_middle, acc_S) - params_.gravity * up_axis(params_.earth);
  p_E += v_E * dt + 0.5 * dt * dt * a_E;
  v_E += a_E * dt;
  return true;
}

void FootTracker::stand(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE,
                        const Motion& motion, double dt) {
  auto& lifting = state_.lifting;
  if (still(motion, params_.gyro_still_rad_s, params_.accel_still_m_s2)) {
    lifting = {};
    return;
  }
  bool saturated = false;
  if (dt > 0.0) {
    saturated = !integrate(gyr_S, acc_S, q_StoE, dt, lifting.p_E, lifting.v_E);
    lifting.s += dt;
  }
  if (still(motion, params_.gyro_moving_rad_s, params_.accel_moving_m_s2)) return;
  // Lift-off, seen now; the swing began at the first sample that left the enter test.
  state_.stance = false;
  state_.still_s = 0.0;
  if (saturated) {
    ++diagnostics_.saturated_samples;
    state_.swing_valid = false;
  } else {
    state_.p_E += lifting.p_E;
    state_.v_E = lifting.v_E;
    state_.swing_s = lifting.s;
  }
  lifting = {};
}

void FootTracker::update(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE,
                         double dt) {
  state_.rate_rad_s = gyr_S.norm();
  const Motion motion{
      .rate_rad_s = state_.rate_rad_s,
      .specific_force_m_s2 = std::abs(acc_S.norm() - params_.gravity),
      .linear_m_s2 = (rotate(q_StoE, acc_S) - params_.gravity * up_axis(params_.earth)).norm(),
  };
  if (state_.stance) {
    stand(gyr_S, acc_S, q_StoE, motion, dt);
    return;
  }
  state_.still_s =
      still(motion, params_.gyro_still_rad_s, params_.accel_still_m_s2) ? state_.still_s + dt : 0.0;
  if (state_.still_s >= params_.still_s) {
    begin_stance();
    return;
  }
  if (dt <= 0.0 || !state_.swing_valid) return;
  state_.swing_s += dt;
  if (state_.swing_s > params_.max_swing_s) {
    ++diagnostics_.frozen_swings;
    state_.swing_valid = false;
    state_.v_E.setZero();
    return;
  }
  const bool landing = state_.still_s > 0.0;
  if (!landing) {
    state_.p_E += state_.landing_dp_E;
    state_.landing_dp_E.setZero();
  }
  if (!integrate(gyr_S, acc_S, q_StoE, dt, landing ? state_.landing_dp_E : state_.p_E, state_.v_E)) {
    ++diagnostics_.saturated_samples;
    state_.swing_valid = false;
    state_.v_E.setZero();
  }
}

}  // namespace mocap::filters
