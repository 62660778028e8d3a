// SPDX-License-Identifier: MIT
// What the accelerometer and magnetometer tell about orientation, shared by every filter.
#pragma once

#include <Eigen/Core>

#include "mocap/filters/conventions.hpp"

namespace mocap::filters {

/// Orientation whose up axis matches the accelerometer and whose north lies in the plane of up and
/// the magnetometer. With no usable magnetometer (NaN or parallel to gravity) the heading is the one
/// of the shortest rotation from the sensor's up to the earth's up.
Quat orientation_from_vectors(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S, EarthFrame frame);

/// Reference field m_E for the magnetometer stage (Madgwick 2010's horizontal projection): the measured
/// field rotated into the earth frame by q, with its horizontal part turned onto north. Because m_E has
/// the measured dip, a magnetometer correction against it cannot bend roll or pitch.
Eigen::Vector3d mag_reference(const Quat& q_StoE, const Eigen::Vector3d& mag_unit_S, EarthFrame frame);

}  // namespace mocap::filters
