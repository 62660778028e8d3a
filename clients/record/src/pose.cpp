// SPDX-License-Identifier: MIT
#include "mocap/record/pose.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "mocap/filters/quaternion.hpp"

namespace mocap::record {

Pose interpolate(const Pose& a, const Pose& b, double u) {
  Pose out;
  out.root_position = a.root_position + u * (b.root_position - a.root_position);
  out.joints.reserve(a.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    out.joints.push_back(
        filters::from_eigen(filters::to_eigen(a.joints[i]).slerp(u, filters::to_eigen(b.joints[i]))));
  }
  return out;
}

Resampler::Resampler(double fps, std::int64_t max_gap_ns) : period_ns_(1e9 / fps), max_gap_ns_(max_gap_ns) {}

std::int64_t Resampler::grid_ns(std::uint64_t k) const {
  return t0_ns_ + std::llround(static_cast<double>(k) * period_ns_);
}

bool Resampler::push(std::int64_t stamp_ns, const Pose& pose, std::vector<Pose>& out) {
  if (!started_) {
    started_ = true;
    t0_ns_ = stamp_ns;
  } else if (stamp_ns < last_ns_) {
    return false;
  }
  for (std::int64_t t = grid_ns(next_); t <= stamp_ns; t = grid_ns(++next_)) {
    if (t == stamp_ns) {
      out.push_back(pose);
    } else if (stamp_ns - last_ns_ > max_gap_ns_) {
      out.push_back(last_);
    } else {
      out.push_back(interpolate(
          last_, pose, static_cast<double>(t - last_ns_) / static_cast<double>(stamp_ns - last_ns_)));
    }
  }
  last_ns_ = stamp_ns;
  last_ = pose;
  return true;
}

}  // namespace mocap::record
