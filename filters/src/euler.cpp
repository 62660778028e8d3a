// SPDX-License-Identifier: MIT
#include "mocap/filters/euler.hpp"

#include <algorithm>
#include <cmath>

#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

EulerZyx to_euler(const Quat& q_in) {
  const Quat q = q_in.normalized();
  const double w = q(0), x = q(1), y = q(2), z = q(3);
  const double sin_pitch = std::clamp(2.0 * (w * y - x * z), -1.0, 1.0);  // eq. 5a
  EulerZyx e;
  e.pitch = std::asin(sin_pitch);
  // Within ~0.001° of ±90° roll and yaw cannot be told apart; put all of it into yaw, from the matrix
  // entries that stay well conditioned there (C01, C11).
  if (std::abs(sin_pitch) > 1.0 - 1e-10) {
    e.roll = 0.0;
    e.yaw = std::atan2(-2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z));
    return e;
  }
  e.roll = std::atan2(2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y));  // eq. 5b
  e.yaw = std::atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z));   // eq. 5c
  return e;
}

Quat from_euler(const EulerZyx& e) {
  const Quat qz(std::cos(0.5 * e.yaw), 0.0, 0.0, std::sin(0.5 * e.yaw));
  const Quat qy(std::cos(0.5 * e.pitch), 0.0, std::sin(0.5 * e.pitch), 0.0);
  const Quat qx(std::cos(0.5 * e.roll), std::sin(0.5 * e.roll), 0.0, 0.0);
  return quat_mul(quat_mul(qz, qy), qx);
}

}  // namespace mocap::filters
