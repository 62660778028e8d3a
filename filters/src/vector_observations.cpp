// SPDX-License-Identifier: MIT
#include "mocap/filters/vector_observations.hpp"

#include <Eigen/Geometry>

#include "mocap/filters/quaternion.hpp"

namespace mocap::filters {

Quat orientation_from_vectors(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S, EarthFrame frame) {
  const Eigen::Vector3d up_S = acc_S.normalized();
  const Eigen::Vector3d east_dir_S =
      mag_S.allFinite() ? Eigen::Vector3d(mag_S.cross(up_S)) : Eigen::Vector3d::Zero();
  // A field within ~0.6° of the vertical leaves north undefined.
  if (east_dir_S.norm() < 1e-2 * mag_S.norm() || !(east_dir_S.norm() > 0.0)) {
    return from_eigen(Eigen::Quaterniond::FromTwoVectors(up_S, up_axis(frame)));
  }
  const Eigen::Vector3d east_S = east_dir_S.normalized();
  const Eigen::Vector3d north_S = up_S.cross(east_S);
  // Rows of C(q) are the earth axes in sensor coordinates.
  Eigen::Matrix3d c;
  if (frame == EarthFrame::kEnu) {
    c.row(0) = east_S;
    c.row(1) = north_S;
    c.row(2) = up_S;
  } else {
    c.row(0) = north_S;
    c.row(1) = east_S;
    c.row(2) = -up_S;
  }
  return canonical(from_eigen(Eigen::Quaterniond(c)));
}

Eigen::Vector3d mag_reference(const Quat& q_StoE, const Eigen::Vector3d& mag_unit_S, EarthFrame frame) {
  const Eigen::Vector3d b_E = rotate(q_StoE, mag_unit_S);
  const Eigen::Vector3d up = up_axis(frame);
  const double vertical = b_E.dot(up);
  const double horizontal = (b_E - vertical * up).norm();
  return horizontal * north_axis(frame) + vertical * up;
}

}  // namespace mocap::filters
