// SPDX-License-Identifier: MIT
#include "mocap/filters/quaternion.hpp"

#include <algorithm>
#include <cmath>

namespace mocap::filters {

Quat quat_from_rotation_vector(const Eigen::Vector3d& rotvec) {
  const double angle = rotvec.norm();
  // sin(θ/2)/θ → 1/2 as θ → 0; the series keeps it exact to double precision below 1e-6 rad.
  const double k = angle < 1e-6 ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), k * rotvec(0), k * rotvec(1), k * rotvec(2));
}

Eigen::Vector3d rotation_vector(const Quat& q) {
  const Quat c = canonical(q);
  const double s = c.tail<3>().norm();
  const double angle = 2.0 * std::atan2(s, c(0));
  const double k = s < 1e-12 ? 2.0 : angle / s;
  return k * c.tail<3>();
}

Quat canonical(const Quat& q) {
  const Quat n = q.normalized();
  return n(0) < 0.0 ? Quat(-n) : n;
}

double angle_between(const Quat& a, const Quat& b) {
  const double d = std::abs(a.normalized().dot(b.normalized()));
  return 2.0 * std::acos(std::min(1.0, d));
}

}  // namespace mocap::filters
