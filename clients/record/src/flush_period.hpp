// SPDX-License-Identifier: MIT
// How often a recording writes what it holds: well inside the promise that kill -9 loses at most the last
// second.
#pragma once

#include <chrono>

namespace mocap::record {

inline constexpr std::chrono::milliseconds kFlushPeriod{500};

/// True once every kFlushPeriod.
class FlushClock {
 public:
  [[nodiscard]] bool due() {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = now + kFlushPeriod;
    return true;
  }

 private:
  std::chrono::steady_clock::time_point next_ = std::chrono::steady_clock::now() + kFlushPeriod;
};

}  // namespace mocap::record
