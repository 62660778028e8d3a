// SPDX-License-Identifier: MIT
#include "mocap/server/orientation_history.hpp"

#include <Eigen/Geometry>

#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/stamp.hpp"

namespace mocap::server {

void OrientationHistory::push(std::int64_t stamp_ns, const filters::Quat& q) {
  if (size_ < kCapacity) {
    ring_[(head_ + size_) % kCapacity] = {stamp_ns, q};
    ++size_;
  } else {
    ring_[head_] = {stamp_ns, q};
    head_ = (head_ + 1) % kCapacity;
  }
}

filters::Quat OrientationHistory::at(std::int64_t stamp_ns) const {
  if (stamp_ns <= oldest_stamp()) return entry(0).q;
  if (stamp_ns >= latest_stamp()) return entry(size_ - 1).q;
  // Stamps increase (the ingest checks refuse any other order): binary search for the bracket.
  std::size_t lo = 0;
  std::size_t hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (entry(mid).stamp_ns <= stamp_ns ? lo : hi) = mid;
  }
  const Entry& a = entry(lo);
  const Entry& b = entry(hi);
  const double u = static_cast<double>(filters::stamp_difference(stamp_ns, a.stamp_ns)) /
                   static_cast<double>(filters::stamp_difference(b.stamp_ns, a.stamp_ns));
  // Eigen's slerp takes the shorter arc, so q and −q in the history do not matter.
  return filters::from_eigen(filters::to_eigen(a.q).slerp(u, filters::to_eigen(b.q)));
}

}  // namespace mocap::server
