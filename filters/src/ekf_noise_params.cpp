// SPDX-License-Identifier: MIT
#include "mocap/filters/ekf_noise_params.hpp"

#include <cmath>

namespace mocap::filters {

double EkfNoiseParams::accel_variance(double acc_norm) const {
  return k_a * std::abs(acc_norm - gravity) + accel_noise * accel_noise;  // eq. 16 with |·|
}

void EkfNoiseParams::validate_into(std::vector<ParamError>& errors) const {
  if (accel_noise == 0.0 && k_a == 0.0)
    errors.push_back({"accel_noise", "and k_a cannot both be 0 (R1 = 0)"});
  if (mag_noise == 0.0) errors.push_back({"mag_noise", "must be > 0 (R2 = 0)"});
  if (initial_covariance == 0.0) errors.push_back({"initial_covariance", "must be > 0"});
}

}  // namespace mocap::filters
