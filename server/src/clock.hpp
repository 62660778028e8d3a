// SPDX-License-Identifier: MIT
// The two clocks the daemon reads: steady for receive times, frames and staleness, the system's for the
// wall time a status carries.
#pragma once

#include <chrono>
#include <cstdint>

namespace mocap::server {

inline std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace mocap::server
