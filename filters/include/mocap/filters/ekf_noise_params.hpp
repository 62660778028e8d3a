// SPDX-License-Identifier: MIT
// The noise model shared by the quaternion EKFs (TwoStageEkf, SingleEkf, RobustTwoStageEkf), so that all
// three read the same YAML keys and the comparison between them is like for like.
#pragma once

#include <array>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/param_field.hpp"

namespace mocap::filters {

struct EkfNoiseParams {
  // Defaults: the best single set for TwoStageEkf and SingleEkf over the 12 BROAD development trials
  // (tools/accuracy_tables.sh); every k_a > 0 made both worse there, so k_a defaults to 0.
  double gyro_noise = 0.01;   ///< σ_ω, gyro white noise (rad/s); builds Q (eq. 15)
  double accel_noise = 0.02;  ///< σ_a, floor of R₁ (normalised accel units) (eq. 16, R_noise = σ_a² I)
  double k_a = 0.0;           ///< weight of |‖a‖ − g| in R₁ (1/(m/s²)) (eq. 16)
  double mag_noise = 0.02;    ///< σ_m, R₂ = σ_m² I (normalised mag units) (eq. 24)
  double gravity = kStandardGravity;  ///< ‖g‖ in eq. 16 (m/s²)
  double initial_covariance = 1e-2;   ///< diagonal of P after initialisation from the first sample
  EarthFrame earth_frame = EarthFrame::kEnu;

  /// R₁ of eq. 16 for an accelerometer reading of norm `acc_norm` (m/s²): k_a·|‖a‖ − g| + σ_a²
  /// (the |·| is ours: as printed, R₁ goes negative whenever ‖a‖ < ‖g‖, in free fall or a jump).
  [[nodiscard]] double accel_variance(double acc_norm) const;
  /// Appends the errors that need more than one field or a strict bound: R₁, R₂ or P that can be 0.
  /// The sign of each field is checked by require_non_negative over the derived struct's fields.
  void validate_into(std::vector<ParamError>& errors) const;
};

/// The fields of EkfNoiseParams as seen from a Params struct P derived from it.
template <class P>
constexpr std::array<ParamField<P>, 7> ekf_noise_fields() {
  return {{
      {"gyro_noise", "sigma_w, gyro white noise (rad/s), eq. 15", &P::gyro_noise},
      {"accel_noise", "sigma_a, floor of R1 (normalised units), eq. 16", &P::accel_noise},
      {"k_a", "weight of |norm(a)-g| in R1 (1/(m/s^2)), eq. 16", &P::k_a},
      {"mag_noise", "sigma_m, R2 = sigma_m^2 I (normalised units), eq. 24", &P::mag_noise},
      {"gravity", "norm of g in eq. 16 (m/s^2)", &P::gravity},
      {"initial_covariance", "diagonal of P after initialisation", &P::initial_covariance},
      {"earth_frame", "enu or ned", &P::earth_frame},
  }};
}

}  // namespace mocap::filters
