// SPDX-License-Identifier: MIT
// A sensor lying still and level, sample by sample: the input of the role tests that need accepted samples
// but no particular motion.
#pragma once

#include <cstdint>

#include "mocap/filters/imu_sample.hpp"

namespace mocap::test {

/// Sample `seq` of a still, level sensor at 100 Hz (gravity only, no magnetometer).
inline filters::ImuSample still_sample(std::uint32_t seq) {
  filters::ImuSample s;
  s.stamp_ns = 1'000'000'000 + static_cast<std::int64_t>(seq) * 10'000'000;
  s.acc_S = {0.0, 0.0, 9.81};
  return s;
}

}  // namespace mocap::test
