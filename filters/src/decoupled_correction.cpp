// SPDX-License-Identifier: MIT
#include "mocap/filters/decoupled_correction.hpp"

#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

Quat apply_decoupled_correction(const Quat& q, const Eigen::Vector4d& dq, Decoupling decoupling,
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
    return (q + masked).normalized();
  }
  // The scalar part of Δq ⊗ q* only rescales q, which normalisation undoes anyway.
  Eigen::Vector4d delta = quat_mul<double>(dq, quat_conj<double>(q));
  delta(0) = 1.0;
  if (tilt) {
    delta(3) = 0.0;
  } else {
    delta(1) = 0.0;
    delta(2) = 0.0;
  }
  return quat_mul<double>(delta, q).normalized();
}

}  // namespace mocap::filters
