// SPDX-License-Identifier: MIT
// The last orientations of one sensor with their stamps, so that a skeleton frame can bring every
// segment to one instant although sensors sample at different times and rates. Fixed capacity, no
// allocation after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "mocap/filters/conventions.hpp"

namespace mocap::server {

class OrientationHistory {
 public:
  /// 64 samples: 64 ms at 1 kHz, more than a frame period of the slowest sensor at 60 Hz or faster.
  static constexpr std::size_t kCapacity = 64;

  void clear() { size_ = 0; }
  void push(std::int64_t stamp_ns, const filters::Quat& q);

  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::int64_t latest_stamp() const { return entry(size_ - 1).stamp_ns; }
  [[nodiscard]] std::int64_t oldest_stamp() const { return entry(0).stamp_ns; }
  /// The orientation at `stamp_ns`: slerp between the samples on either side; outside the stored span,
  /// the nearest end (a sensor is never extrapolated). Must not be empty.
  [[nodiscard]] filters::Quat at(std::int64_t stamp_ns) const;

 private:
  struct Entry {
    std::int64_t stamp_ns;
    filters::Quat q;
  };
  /// The i-th oldest entry.
  [[nodiscard]] const Entry& entry(std::size_t i) const { return ring_[(head_ + i) % kCapacity]; }

  std::array<Entry, kCapacity> ring_{};
  std::size_t head_ = 0;  ///< index of the oldest entry
  std::size_t size_ = 0;
};

}  // namespace mocap::server
