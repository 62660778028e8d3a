// SPDX-License-Identifier: MIT
// One foot-mounted IMU as pedestrian navigation uses it: a zero-velocity detector with hysteresis tells
// stance from swing, and between stances the foot's specific force, turned into the earth frame by its
// orientation filter's estimate, is integrated twice (strapdown). At each stance the velocity is known to
// be zero (a zero-velocity update): the velocity error found there is taken to have grown linearly over the
// swing, as x-io's Gait-Tracking example assumes, so the position is corrected by half of it times the
// swing's length; this causal form ends every step where the offline linear de-drift would. Both ends of
// a swing are taken from the first sample that shows them, not from the one the hysteresis decides on: a
// lift-off counts from the first sample that left the still test, a landing holds the foot from the first
// still one. Each reading is taken as the mean over its interval, as the orientation filter takes it.
// Pure math.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

struct FootTrackerParams {
  /// Stance begins after `still_s` with the rate below `gyro_still` and | |a| − g | below `accel_still`,
  /// and ends at the first sample with either above its `moving` twin: the hysteresis that keeps one
  /// noisy sample from splitting a stance.
  double gyro_still_rad_s = 0.6;
  double gyro_moving_rad_s = 1.2;
  double accel_still_m_s2 = 0.8;
  double accel_moving_m_s2 = 2.0;
  /// No sample whose linear acceleration (the specific force turned into the earth frame, minus gravity)
  /// exceeds this is still: a foot pushing off forwards or sideways turns its specific force away from the
  /// vertical while its length stays near g. Far above what a tilt error of a few degrees makes of gravity.
  double accel_linear_m_s2 = 2.0;
  double still_s = 0.04;
  /// A swing longer than this is no step (a sensor that went quiet, a foot held up, a reboot): the
  /// position stops integrating until the next stance instead of running away on the velocity error.
  double max_swing_s = 2.5;
  /// Beyond this the accelerometer is taken to be saturated (a jump's landing): the sample is not
  /// integrated, and the swing it ends gets no drift correction.
  double accel_limit_m_s2 = 150.0;
  double gravity = kStandardGravity;
  EarthFrame earth = EarthFrame::kEnu;  ///< the frame q_StoE is in, and the track
};

struct FootTrackerState {
  bool stance = true;                             ///< the foot stands on the floor
  double still_s = 0.0;                           ///< s the readings have been still (enter test)
  double swing_s = 0.0;                           ///< s since the last stance ended
  bool swing_valid = true;                        ///< no saturated or over-long part in this swing
  double rate_rad_s = 0.0;                        ///< |gyro| of the last sample: how still it stands
  Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  ///< the sensor's position, earth frame, m
  Eigen::Vector3d v_E = Eigen::Vector3d::Zero();  ///< its velocity, m/s (zero in stance)
  /// In stance, the track since the last sample that passed the enter test: a foot leaves the floor before
  /// its readings cross the `moving` thresholds, and what it moved in between belongs to the swing.
  struct Lifting {
    Eigen::Vector3d p_E = Eigen::Vector3d::Zero();  ///< displacement since then, m
    Eigen::Vector3d v_E = Eigen::Vector3d::Zero();  ///< velocity, m/s
    double s = 0.0;                                 ///< its length
  } lifting;
  /// In swing, what the track moved since the readings turned still: held out of p_E until the stance is
  /// confirmed (a landed foot stands where it landed, not where the velocity error takes it over
  /// `still_s`) or the motion goes on (then it is added: it was a still moment of the swing).
  Eigen::Vector3d landing_dp_E = Eigen::Vector3d::Zero();
};

/// What the tracker refused to integrate, for the logs and tests.
struct FootTrackerDiagnostics {
  std::uint64_t saturated_samples = 0;  ///< samples not integrated (accel_limit)
  std::uint64_t frozen_swings = 0;      ///< swings that reached max_swing_s
};

class FootTracker {
 public:
  explicit FootTracker(const FootTrackerParams& params = {}) : params_(params) {}

  /// Feeds one sample taken dt s after the previous one: gyroscope (rad/s) and accelerometer (m/s²) in
  /// the sensor frame, and the sensor's orientation q_StoE from its filter. dt = 0 (a repeated stamp)
  /// updates the stance test but moves nothing.
  void update(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE, double dt);
  /// Moves the whole track by `delta_E` (the body's pinning, or a reset to the origin).
  void shift(const Eigen::Vector3d& delta_E) { state_.p_E += delta_E; }

  [[nodiscard]] const FootTrackerState& state() const { return state_; }
  [[nodiscard]] const FootTrackerDiagnostics& diagnostics() const { return diagnostics_; }
  [[nodiscard]] const FootTrackerParams& params() const { return params_; }

 private:
  /// What the zero-velocity test looks at in one sample.
  struct Motion {
    double rate_rad_s;           ///< |gyro|
    double specific_force_m_s2;  ///< | |a| − g |
    double linear_m_s2;          ///< |a turned into the earth frame − g·up|
  };
  [[nodiscard]] bool still(const Motion& motion, double gyro_limit, double accel_limit) const;
  void begin_stance();
  /// In stance: holds the foot, and tracks a lift-off the hysteresis has not seen yet.
  void stand(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE,
             const Motion& motion, double dt);
  /// One strapdown step of p and v; false when the sample is saturated.
  [[nodiscard]] bool integrate(const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, const Quat& q_StoE,
                               double dt, Eigen::Vector3d& p_E, Eigen::Vector3d& v_E) const;

  FootTrackerParams params_;
  FootTrackerState state_;
  FootTrackerDiagnostics diagnostics_;
};

}  // namespace mocap::filters
