// SPDX-License-Identifier: MIT
// The lab instruments' synthetic sensor (mocap/bench/turning_sensor.hpp) as the wire's ImuSample.
#pragma once

#include "ImuSample.h"

namespace mocap::clients::loadbench {

/// Sets `s`'s gyro, accel and mag to the turning sensor `phase_rad` ahead at `t_s`; the rest stays.
void set_turning_motion(mocap::ImuSample& s, double t_s, double phase_rad = 0.0);

}  // namespace mocap::clients::loadbench
