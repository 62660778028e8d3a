// SPDX-License-Identifier: MIT
// One instant of an actor, as much of it as a BVH frame holds, and the fixed-rate resampling of a stream of
// them (the skeleton frames come at the daemon's instants, a BVH has one Frame Time).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mocap/filters/conventions.hpp"

namespace mocap::record {

/// The root segment's origin (skeleton frame F, m) and every segment's joint (parent → segment; a root:
/// segment → F), in configuration order. With these and the configuration's offsets, forward kinematics
/// gives every position (docs/skeleton.md).
struct Pose {
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  std::vector<filters::Quat> joints;
};

/// `a` at u = 0 to `b` at u = 1: positions linearly, joints by slerp (the shorter way).
[[nodiscard]] Pose interpolate(const Pose& a, const Pose& b, double u);

/// Turns poses at increasing, irregular instants into poses at t0 + k / fps, k = 0, 1, ..., where t0 is the
/// first pose's instant: each one interpolated between the two poses around it, or a pose itself where its
/// instant falls on the grid. Across a pause longer than `max_gap_ns` the earlier pose is held (no motion is
/// made up where none was seen).
class Resampler {
 public:
  explicit Resampler(double fps, std::int64_t max_gap_ns = 500'000'000);

  /// Feeds the next pose and appends to `out` the grid poses up to its instant. A pose older than the
  /// previous one is ignored (returns false); one at the same instant replaces it.
  bool push(std::int64_t stamp_ns, const Pose& pose, std::vector<Pose>& out);

  /// The instant of grid pose `k`.
  [[nodiscard]] std::int64_t grid_ns(std::uint64_t k) const;
  [[nodiscard]] bool started() const { return started_; }

 private:
  double period_ns_;
  std::int64_t max_gap_ns_;
  bool started_ = false;
  std::int64_t t0_ns_ = 0;
  std::uint64_t next_ = 0;  ///< the next grid pose to emit
  std::int64_t last_ns_ = 0;
  Pose last_;
};

}  // namespace mocap::record
