// SPDX-License-Identifier: MIT
// Differences of nanosecond stamps that may come from anywhere (a sensor's clock, the network): a - b
// overflows int64 for extreme stamps, which is undefined behaviour, so every difference of two stamps goes
// through stamp_difference().
#pragma once

#include <cstdint>
#include <limits>

namespace mocap::filters {

/// a − b in ns, saturated to the int64 range.
[[nodiscard]] constexpr std::int64_t stamp_difference(std::int64_t a, std::int64_t b) {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d)) {
    return a > b ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  }
  return d;
}

/// a − b in seconds.
[[nodiscard]] constexpr double stamp_difference_s(std::int64_t a, std::int64_t b) {
  return 1e-9 * static_cast<double>(stamp_difference(a, b));
}

}  // namespace mocap::filters
