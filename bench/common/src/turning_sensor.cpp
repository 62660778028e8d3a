// SPDX-License-Identifier: MIT
#include "mocap/bench/turning_sensor.hpp"

#include <cmath>

namespace mocap::bench {

TurningSensorReading turning_sensor(double t_s, double phase_rad) {
  constexpr double kYawRate = 0.5;  // rad/s
  constexpr double kGravity = 9.81;
  constexpr double kNorth = 0.2;
  constexpr double kDown = -0.4;
  // The earth field seen from a sensor turned by `yaw`: R_z(yaw)ᵀ m_E.
  const double yaw = phase_rad + kYawRate * t_s;
  return {
      {0.0, 0.0, kYawRate}, {0.0, 0.0, kGravity}, {std::sin(yaw) * kNorth, std::cos(yaw) * kNorth, kDown}};
}

}  // namespace mocap::bench
