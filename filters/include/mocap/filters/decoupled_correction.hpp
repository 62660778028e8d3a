// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/param_field.hpp"

namespace mocap::filters {

/// Which part of the orientation a stage may change.
enum class CorrectionPart {
  kTilt,     ///< stage 1: roll and pitch (eq. 21)
  kHeading,  ///< stage 2: yaw (eq. 26)
};

/// q ⊕ Δq restricted to one part, under either reading of eqs. 21 and 26 (filters/README.md):
/// literal zeroes quaternion components of the additive Δq; geometric turns Δq into the earth-frame
/// rotation vector of q + Δq ≈ (1 + Δq ⊗ q*) ⊗ q and keeps its horizontal (tilt) or vertical (heading)
/// part. Returns the normalised result (eq. 3).
Quat apply_decoupled_correction(const Quat& q, const Eigen::Vector4d& dq, Decoupling decoupling,
                                CorrectionPart part);

}  // namespace mocap::filters
