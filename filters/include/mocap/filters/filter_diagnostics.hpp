// SPDX-License-Identifier: MIT
// What a filter can tell a user diagnosing one segment after each update, in plain fields (as PX4
// publishes its estimator's innovations and flags): the common part of every filter's Diagnostics, and
// what OrientationFilter::diagnostics() returns for any of them. A filter that has no such notion leaves
// the field at its default; each field says which filters fill it.
#pragma once

#include <Eigen/Core>

namespace mocap::filters {

struct FilterDiagnostics {
  /// Not initialised yet (every filter), or still in its start-up phase (robust_two_stage_ekf's
  /// init_time): orientations are not to be trusted for a calibration yet.
  bool initialising = true;
  bool at_rest = false;      ///< the sensor is still and the gyro measures its bias (robust_two_stage_ekf)
  bool accel_gated = false;  ///< accelerometer skipped: too far from 1 g, or turning (robust_two_stage_ekf)
  bool mag_rejected =
      false;  ///< the magnetometer was skipped: field off its reference (robust_two_stage_ekf)
  /// The heading comes from the magnetometer; false in 6D or before the first field sample
  /// (robust_two_stage_ekf).
  bool heading_initialised = false;
  bool bias_estimated = false;  ///< gyr_bias_S and gyr_bias_sigma are estimates (robust_two_stage_ekf)
  Eigen::Vector3d gyr_bias_S = Eigen::Vector3d::Zero();      ///< gyro bias estimate, rad/s
  Eigen::Vector3d gyr_bias_sigma = Eigen::Vector3d::Zero();  ///< its standard deviation per axis, rad/s
  /// Accelerometer against the estimated up axis: the length of the difference of the unit vectors
  /// (≈ the angle in rad when small); 0 when the accelerometer was not used.
  double accel_innovation = 0.0;
  /// Magnetometer against the estimated heading, rad (signed: the field's heading off north); 0 when the
  /// magnetometer was not used. With scalar_heading off, the length of the 3-vector residual.
  double heading_innovation = 0.0;
  double mag_norm_ratio = 0.0;  ///< ‖m‖ over its learned reference: 1 undisturbed, 0 without field sample
  double mag_dip_error = 0.0;   ///< rad: dip angle minus its learned reference
};

}  // namespace mocap::filters
