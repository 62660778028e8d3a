// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace mocap::filters {

/// Quaternions are Hamilton, stored [w, x, y, z] in an Eigen::Vector4d. `q_StoE` rotates sensor-frame
/// coordinates into earth-frame coordinates: v_E = q ⊗ v_S ⊗ q*.
using Quat = Eigen::Vector4d;

/// Earth frames a filter can estimate in. Both have their vertical axis on index 2 (z), so "tilt" is
/// the x/y part of an earth-frame rotation and "heading" its z part in either frame.
enum class EarthFrame {
  kEnu,  ///< x east, y (magnetic) north, z up: BROAD's and VQF's frame
  kNed,  ///< x (magnetic) north, y east, z down: aerospace convention
};

inline constexpr double kStandardGravity = 9.80665;  ///< m/s²

/// Unit vector pointing up (away from the earth's centre), in earth coordinates. An accelerometer at
/// rest measures specific force along it (paper eq. 7).
inline Eigen::Vector3d up_axis(EarthFrame frame) {
  return frame == EarthFrame::kEnu ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(0.0, 0.0, -1.0);
}

/// Unit vector pointing to magnetic north, in earth coordinates.
inline Eigen::Vector3d north_axis(EarthFrame frame) {
  return frame == EarthFrame::kEnu ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
}

/// Rotation taking ENU coordinates to NED coordinates (and back: it is its own inverse up to sign).
inline Quat q_EnuToNed() { return Quat(0.0, 0.7071067811865476, 0.7071067811865476, 0.0); }

}  // namespace mocap::filters
