// SPDX-License-Identifier: MIT
#pragma once

#include "mocap/filters/conventions.hpp"

namespace mocap::filters {

/// Intrinsic ZYX Euler angles in radians (paper eq. 5): q = Rz(yaw) ⊗ Ry(pitch) ⊗ Rx(roll).
struct EulerZyx {
  double roll = 0.0;   ///< φ about x, (−π, π]
  double pitch = 0.0;  ///< θ about y, [−π/2, π/2]
  double yaw = 0.0;    ///< ψ about z, (−π, π]
};

/// Euler angles of a unit quaternion. At |pitch| = 90° roll and yaw are not unique: roll is set to 0
/// and yaw carries their combination, so the output stays finite and converts back to the same q.
EulerZyx to_euler(const Quat& q);

/// Unit quaternion of ZYX Euler angles.
Quat from_euler(const EulerZyx& e);

}  // namespace mocap::filters
