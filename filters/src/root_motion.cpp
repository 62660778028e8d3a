// SPDX-License-Identifier: MIT
#include "mocap/filters/root_motion.hpp"

#include <cmath>

namespace mocap::filters {

RootMotion::RootMotion(const RootMotionParams& params)
    : params_(params), feet_{FootTracker(params.foot), FootTracker(params.foot)} {}

void RootMotion::update_foot(std::size_t foot, const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S,
                             const Quat& q_StoE, double dt) {
  feet_.at(foot).update(gyr_S, acc_S, q_StoE, dt);
}

void RootMotion::update_body(const std::array<std::optional<Eigen::Vector3d>, 2>& r_E, double dt) {
  std::array<bool, 2> stands{};
  for (std::size_t f = 0; f < 2; ++f) stands[f] = r_E[f] && feet_[f].state().stance;
  // Where the root is now by the feet that were already pinned (or, with none, by its last velocity): a
  // foot that lands is pinned from there. From the last output it would lag by one frame's motion, which
  // adds up over every step.
  Eigen::Vector3d now = state_.p_E + state_.v_E * dt;
  Eigen::Vector3d held_sum = Eigen::Vector3d::Zero();
  double held_weight = 0.0;
  for (std::size_t f = 0; f < 2; ++f) {
    if (!stands[f] || !state_.pinned[f]) continue;
    held_sum += pin_weight(f) * (state_.pin_E[f] - *r_E[f]);
    held_weight += pin_weight(f);
  }
  if (held_weight > 0.0) now = held_sum / held_weight + state_.offset_E;

  Eigen::Vector3d pinned_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertial_sum = Eigen::Vector3d::Zero();
  double pinned_weight = 0.0;
  double inertial_weight = 0.0;
  unsigned pinned_mask = 0;
  unsigned inertial_mask = 0;
  for (std::size_t f = 0; f < 2; ++f) {
    if (stands[f] && !state_.pinned[f]) {
      // It landed: pin it where the body puts it now (on the last level if it is close), and restart its
      // inertial track there.
      Eigen::Vector3d pin = now + *r_E[f];
      if (state_.has_level && std::abs(pin.z() - state_.level_z) < params_.level_snap_m)
        pin.z() = state_.level_z;
      state_.level_z = pin.z();
      state_.has_level = true;
      state_.pin_E[f] = pin;
      feet_[f].shift(pin - feet_[f].state().p_E);
    }
    state_.pinned[f] = stands[f];
    if (stands[f]) {
      pinned_sum += pin_weight(f) * (state_.pin_E[f] - *r_E[f]);
      pinned_weight += pin_weight(f);
      pinned_mask |= 1u << f;
    } else if (r_E[f] && feet_[f].state().swing_valid) {
      // Weighted by stillness, as the pins are: a foot about to land (its tracker holds it while its
      // stance is confirmed) carries the root, not the other one still swinging with its track's error.
      inertial_sum += pin_weight(f) * (feet_[f].state().p_E - *r_E[f]);
      inertial_weight += pin_weight(f);
      inertial_mask |= 4u << f;
    }
  }
  if (pinned_mask != 0) {
    output(pinned_sum / pinned_weight, now, pinned_mask, RootSource::kPinned, dt);
  } else if (inertial_mask != 0) {
    output(inertial_sum / inertial_weight, now, inertial_mask, RootSource::kInertial, dt);
  } else {
    output(state_.p_E - state_.offset_E, state_.p_E, 0, RootSource::kFrozen, dt);
  }
}

double RootMotion::pin_weight(std::size_t foot) const {
  const double rate = feet_[foot].state().rate_rad_s / params_.still_rate_rad_s;
  return 1.0 / (1.0 + rate * rate);
}

void RootMotion::update_feet_only(const std::array<bool, 2>& tracked, double dt) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  unsigned mask = 0;
  int count = 0;
  for (std::size_t f = 0; f < 2; ++f) {
    const bool stands = tracked[f] && feet_[f].state().stance;
    if (stands && !state_.pinned[f]) {
      // It landed: on the last level if it is close, as in body mode.
      const double z = feet_[f].state().p_E.z();
      const double level = land_on_level(z);
      feet_[f].shift(Eigen::Vector3d(0.0, 0.0, level - z));
    }
    state_.pinned[f] = stands;
    if (!tracked[f]) continue;
    sum += feet_[f].state().p_E;
    mask |= 4u << f;
    ++count;
  }
  if (count > 0) {
    output(sum / count, state_.p_E + state_.v_E * dt, mask, RootSource::kInertial, dt);
  } else {
    output(state_.p_E - state_.offset_E, state_.p_E, 0, RootSource::kFrozen, dt);
  }
}

double RootMotion::land_on_level(double z) {
  if (state_.has_level && std::abs(z - state_.level_z) < params_.level_snap_m) z = state_.level_z;
  state_.level_z = z;
  state_.has_level = true;
  return z;
}

void RootMotion::output(const Eigen::Vector3d& raw, const Eigen::Vector3d& now, unsigned mask,
                        RootSource source, double dt) {
  if (mask != state_.sources_mask) {
    // A handover: the step from where the old source has the root now to the new source is taken out of
    // the output, then decays.
    state_.offset_E = now - raw;
    state_.sources_mask = mask;
  } else if (dt > 0.0) {
    state_.offset_E *= std::exp(-dt / params_.handover_s);
  }
  const Eigen::Vector3d p = raw + state_.offset_E;
  // Two updates at one instant (both feet's samples of one tick) keep the velocity of the last step.
  if (source == RootSource::kFrozen) {
    state_.v_E.setZero();
    state_.velocity_E.setZero();
  } else if (dt > 0.0) {
    state_.v_E = (p - state_.p_E) / dt;
    state_.velocity_E += (1.0 - std::exp(-dt / params_.velocity_tau_s)) * (state_.v_E - state_.velocity_E);
  }
  state_.p_E = p;
  state_.source = source;
}

void RootMotion::reset(const Eigen::Vector3d& p_E) {
  const Eigen::Vector3d delta = p_E - state_.p_E;
  for (std::size_t f = 0; f < 2; ++f) feet_[f].shift(delta);
  // The feet are pinned again where the body puts them from now on, and the floor is theirs: a reset
  // after a new calibration comes with another chain, which the old pins would hang the root from.
  state_.pinned = {};
  state_.has_level = false;
  state_.offset_E.setZero();
  state_.sources_mask = 0;
  state_.p_E = p_E;
  state_.v_E.setZero();
  state_.velocity_E.setZero();
}

}  // namespace mocap::filters
