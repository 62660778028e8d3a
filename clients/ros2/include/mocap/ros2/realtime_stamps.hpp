// SPDX-License-Identifier: MIT
// ROS 2 stamps are the host's realtime clock (what ROS 2 nodes and RViz compare with); mocapd's frames are
// stamped by the sensors' clock. A frame's ROS stamp is its stamp plus the lower envelope of (realtime
// arrival − stamp) over the frames so far (mocap/server/clock_offset.hpp): the clock offset plus the
// smallest delivery delay seen, following drift. A sensor clock that jumps back (a restarted hub or sim) by
// more than kResyncNs starts the envelope again.
#pragma once

#include <cstdint>

#include "mocap/filters/stamp.hpp"
#include "mocap/server/clock_offset.hpp"

namespace mocap::ros2 {

class RealtimeStamps {
 public:
  static constexpr std::int64_t kResyncNs = 1'000'000'000;

  /// The realtime instant of a frame stamped `stamp_ns` that arrived at realtime `arrival_ns`. Returns
  /// true in `resynced` when the envelope started again.
  std::int64_t map(std::int64_t stamp_ns, std::int64_t arrival_ns, bool& resynced) {
    const std::int64_t sample = filters::stamp_difference(arrival_ns, stamp_ns);
    const auto offset = offset_.offset_ns();
    resynced = offset && filters::stamp_difference(sample, *offset) > kResyncNs;
    if (resynced) offset_.reset();
    offset_.add(stamp_ns, arrival_ns);
    return stamp_ns + *offset_.offset_ns();
  }

 private:
  server::ClockOffset offset_;
};

}  // namespace mocap::ros2
