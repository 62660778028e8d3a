// SPDX-License-Identifier: MIT
// How one sensor's clock relates to the host's: the lower envelope of (receive time − stamp) over its
// samples, i.e. the clock offset plus the smallest delivery delay. Skeleton frames use it to bring sensors
// whose clocks differ (a sensor that rebooted, sensors without a common clock) to one instant.
#pragma once

#include <cstdint>
#include <optional>

#include "mocap/filters/stamp.hpp"

namespace mocap::server {

class ClockOffset {
 public:
  /// How far the envelope may rise per sample, so that it follows clock drift (100 ppm at 100 Hz is
  /// 1 µs per sample) while a delayed sample does not move it.
  static constexpr std::int64_t kRisePerSampleNs = 2'000;

  void reset() { offset_ns_.reset(); }
  void add(std::int64_t stamp_ns, std::int64_t receive_ns) {
    const std::int64_t sample = filters::stamp_difference(receive_ns, stamp_ns);
    offset_ns_ =
        offset_ns_ ? std::min(filters::stamp_difference(*offset_ns_, -kRisePerSampleNs), sample) : sample;
  }
  /// receive − stamp of the promptest recent sample; nullopt before the first.
  [[nodiscard]] std::optional<std::int64_t> offset_ns() const { return offset_ns_; }

 private:
  std::optional<std::int64_t> offset_ns_;
};

}  // namespace mocap::server
