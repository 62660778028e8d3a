// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

/// Which part of the orientation a stage may change.
enum class CorrectionPart {
  kTilt,     ///< stage 1: roll and pitch (eq. 21)
  kHeading,  ///< stage 2: yaw (eq. 26)
};

/// q ⊕ Δq restricted to one part, under either reading of eqs. 21 and 26 (filters/README.md):
/// literal zeroes quaternion components of the additive Δq; geometric turns Δq into the earth-frame
/// rotation vector of q + Δq ≈ (1 + Δq ⊗ q*) ⊗ q and keeps its horizontal (tilt) or vertical (heading)
/// part. Returns the normalised result (eq. 3). Inline: it runs twice per sample in every two-stage filter.
inline Quat apply_decoupled_correction(const Quat& q, const Eigen::Vector4d& dq, Decoupling decoupling,
                                       CorrectionPart part) {
  const bool tilt = part == CorrectionPart::kTilt;
  if (decoupling == Decoupling::kLiteral) {
    Eigen::Vector4d masked = dq;
    if (tilt) {
      masked(3) = 0.0;  // eq. 21
    } else {
      masked(1) = 0.0;  // eq. 26
      masked(2) = 0.0;
    }
    return normalised(Quat(q + masked));
  }
  // The scalar part of Δq ⊗ q* only rescales q, which normalisation undoes anyway: δ = (1, x, y, z) with
  // the kept part of its vector. In scalars, not as an Eigen vector whose elements are set one by one: that
  // goes through memory, and its reload waits for the stores.
  const Eigen::Vector4d d = quat_mul<double>(dq, quat_conj<double>(q));
  const double x = tilt ? d(1) : 0.0;
  const double y = tilt ? d(2) : 0.0;
  const double z = tilt ? 0.0 : d(3);
  const Quat delta_q(q(0) - x * q(1) - y * q(2) - z * q(3), q(1) + x * q(0) + y * q(3) - z * q(2),
                     q(2) - x * q(3) + y * q(0) + z * q(1), q(3) + x * q(2) - y * q(1) + z * q(0));  // δ ⊗ q
  // ‖δ ⊗ q‖ = ‖δ‖ ‖q‖: the norm is known before the product, so its inverse is formed alongside it
  // instead of after it.
  const double delta_squared_norm = (1.0 + y * y) + (x * x + z * z);
  return inverse_sqrt_near_one(delta_squared_norm * q.squaredNorm()) * delta_q;
}

}  // namespace mocap::filters
