// SPDX-License-Identifier: MIT
// Rest detection as VQF does it (Laidig & Seel 2023): the sensor is still while its gyroscope and
// accelerometer stay close to their own low-passed values for a while. Neither test depends on the gyro
// bias estimate, so a large bias at power-on does not hide the rest that is to measure it; and at rest
// the low-passed gyro is the bias, with far less noise than one sample.
#pragma once

#include <Eigen/Core>

#include "mocap/filters/low_pass.hpp"

namespace mocap::filters {

/// What the rest detector remembers between samples; part of the filter's State.
struct RestDetectorState {
  MeanStartLowPassState gyr_lp;                          ///< memory of the gyro low-pass
  MeanStartLowPassState acc_lp;                          ///< memory of the accelerometer low-pass
  Eigen::Vector3d gyr_mean_S = Eigen::Vector3d::Zero();  ///< low-passed gyro (rad/s): the bias at rest
  Eigen::Vector3d acc_mean_S = Eigen::Vector3d::Zero();  ///< low-passed accelerometer (m/s²)
  double still_duration = 0.0;                           ///< s the readings have stayed close
};

struct RestThresholds {
  double tau;    ///< s, time constant of both low-passes
  double gyro;   ///< rad/s: largest deviation of the gyro from its low-pass, and of that from 0 per axis
  double accel;  ///< m/s²: largest deviation of the accelerometer from its low-pass
  double min_duration;  ///< s the deviations must stay below the thresholds
};

class RestDetector {
 public:
  explicit RestDetector(const RestThresholds& thresholds)
      : thresholds_(thresholds), low_pass_(thresholds.tau) {}

  /// Feeds one sample taken dt after the previous one; returns true while at rest.
  bool update(RestDetectorState& s, const Eigen::Vector3d& gyr_S, const Eigen::Vector3d& acc_S, double dt) {
    const SecondOrderLowPass& lp = low_pass_.at(dt);
    s.gyr_mean_S = step_from_mean(lp, thresholds_.tau, s.gyr_lp, gyr_S, dt);
    s.acc_mean_S = step_from_mean(lp, thresholds_.tau, s.acc_lp, acc_S, dt);
    const double g2 = thresholds_.gyro * thresholds_.gyro;
    // A mean rate above the threshold about any axis is a slow turn, not a bias (VQF's bias clip).
    const bool still = (gyr_S - s.gyr_mean_S).squaredNorm() < g2 &&
                       s.gyr_mean_S.cwiseAbs().maxCoeff() < thresholds_.gyro &&
                       (acc_S - s.acc_mean_S).squaredNorm() < thresholds_.accel * thresholds_.accel;
    s.still_duration = still ? s.still_duration + dt : 0.0;
    return s.still_duration >= thresholds_.min_duration;
  }

 private:
  RestThresholds thresholds_;
  LowPassAtRate low_pass_;  ///< one design for both: the same time constant
};

}  // namespace mocap::filters
