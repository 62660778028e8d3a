// SPDX-License-Identifier: MIT
// The BROAD orientation error metrics (../shared/data/broad/README.md, upstream broad_utils.calculateRMSE):
// the error quaternion q_e = q_imu ⊗ q_opt* in the earth frame, split into a heading part (about the
// earth's vertical) and an inclination part, each reduced to an RMSE over the movement phase.
#pragma once

#include <cstddef>
#include <limits>
#include <span>

#include "mocap/clients/trial_csv.hpp"
#include "mocap/filters/conventions.hpp"

namespace mocap::clients {

/// Errors of one sample, in radians, each in [0, π].
struct OrientationError {
  double total = 0.0;
  double heading = 0.0;
  double inclination = 0.0;
};

/// The error of the estimate `q_imu` against the truth `q_opt` (both q_StoE; neither needs unit norm).
OrientationError orientation_error(const filters::Quat& q_imu, const filters::Quat& q_opt);

/// RMSEs in degrees; NaN (and samples 0) when no sample qualified, e.g. a trial without truth.
struct BroadRmse {
  double total_deg = std::numeric_limits<double>::quiet_NaN();
  double heading_deg = std::numeric_limits<double>::quiet_NaN();
  double inclination_deg = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples = 0;  ///< rows that entered the RMSE (movement == 1, finite truth)

  [[nodiscard]] bool valid() const { return samples > 0; }
};

/// RMSE of one estimate per row of `trial` (estimates[i] belongs to trial.rows[i]) over the rows with
/// movement == 1 and finite truth. Throws std::invalid_argument when the counts differ.
BroadRmse broad_rmse(const Trial& trial, std::span<const filters::Quat> estimates);

/// Mean of the per-trial RMSEs over the valid trials (BROAD averages trials, not samples); samples is
/// their sum. Invalid when no trial is valid.
BroadRmse mean_rmse(std::span<const BroadRmse> trials);

}  // namespace mocap::clients
