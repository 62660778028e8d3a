// SPDX-License-Identifier: MIT
// The synthetic sensor the lab instruments send: cheap to make, and one a filter can follow, so that a load
// test measures transport and ingest, not a filter that diverged.
#pragma once

#include <array>

namespace mocap::bench {

/// One reading of the turning sensor, in its own frame (rad/s, m/s², gauss).
struct TurningSensorReading {
  std::array<double, 3> gyro;
  std::array<double, 3> accel;
  std::array<double, 3> mag;
};

/// A level sensor turning about the vertical at 0.5 rad/s, `phase_rad` ahead at t = 0: gyro, accel and
/// magnetometer agree (ENU, field north and down). Gravity is a round 9.81 m/s², not
/// filters::kStandardGravity, so the samples stay those of the figures in docs/results/.
[[nodiscard]] TurningSensorReading turning_sensor(double t_s, double phase_rad = 0.0);

}  // namespace mocap::bench
