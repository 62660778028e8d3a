// SPDX-License-Identifier: MIT
#include "turning_sample.hpp"

#include <array>

#include "mocap/bench/turning_sensor.hpp"

namespace mocap::clients::loadbench {

namespace {

void set(mocap::Vector3& v, const std::array<double, 3>& xyz) {
  v.x(xyz[0]);
  v.y(xyz[1]);
  v.z(xyz[2]);
}

}  // namespace

void set_turning_motion(mocap::ImuSample& s, double t_s, double phase_rad) {
  const bench::TurningSensorReading r = bench::turning_sensor(t_s, phase_rad);
  set(s.gyro(), r.gyro);
  set(s.accel(), r.accel);
  set(s.mag(), r.mag);
}

}  // namespace mocap::clients::loadbench
