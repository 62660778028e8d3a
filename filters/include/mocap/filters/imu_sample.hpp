// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

namespace mocap::filters {

/// One raw IMU sample as filters see it: no transport type ever reaches a filter.
struct ImuSample {
  std::int64_t stamp_ns = 0;                        ///< sensor clock; filters take dt from consecutive stamps
  Eigen::Vector3d gyr_S = Eigen::Vector3d::Zero();  ///< angular rate, rad/s, sensor frame
  Eigen::Vector3d acc_S = Eigen::Vector3d::Zero();  ///< specific force, m/s², sensor frame
  /// Magnetic field, any unit (only its direction is used); NaN in any component means "absent".
  Eigen::Vector3d mag_S = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());

  /// A field with a length: not absent, not zero, and not so large (components near 1e308) that its
  /// squared length overflows, which a filter's normalisation would turn into NaN.
  [[nodiscard]] bool has_mag() const {
    const double squared = mag_S.squaredNorm();
    return std::isfinite(squared) && squared > 0.0;
  }
};

}  // namespace mocap::filters
