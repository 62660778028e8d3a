// SPDX-License-Identifier: MIT
// The body as a kinematic tree: where each segment's bone starts and ends given every segment's
// orientation, and each joint's rotation. Pure math on the configuration; no filter, no DDS.
//
// Frames (docs/skeleton.md): every segment frame is the subject's body frame in the N-pose (x forward,
// y left, z up); F is the skeleton frame. A segment's origin is its proximal joint, at `offset` in its
// parent's frame from the parent's origin (a root: in F); its bone runs `length` along `direction`.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

/// Where one segment's bone is, in the skeleton frame, m.
struct BonePlacement {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< proximal joint
  Eigen::Vector3d end = Eigen::Vector3d::Zero();     ///< distal end
};

class SkeletonModel {
 public:
  /// `config.segments` must be ordered parents first (load_config does so).
  explicit SkeletonModel(const SkeletonConfig& config);

  [[nodiscard]] std::size_t size() const { return parent_.size(); }
  [[nodiscard]] std::optional<std::size_t> parent(std::size_t index) const { return parent_[index]; }
  /// The first root in configuration order: the segment whose heading is the subject's (the pelvis).
  [[nodiscard]] std::size_t root() const { return 0; }

  /// Every segment's bone from every segment's orientation (segment → F), parents first. With
  /// `floor`, all are shifted along z so that the lowest origin or end is at z = 0; returns that shift.
  double forward_kinematics(std::span<const filters::Quat> q_SegToF, std::span<BonePlacement> out) const;
  /// One segment's bone, walking only its ancestors (O(depth)), shifted by `z_shift` along z.
  [[nodiscard]] BonePlacement place(std::size_t index, std::span<const filters::Quat> q_SegToF,
                                    double z_shift) const;

  /// Parent → segment rotation; for a root, its orientation.
  [[nodiscard]] filters::Quat joint(std::size_t index, std::span<const filters::Quat> q_SegToF) const;

 private:
  [[nodiscard]] Eigen::Vector3d origin(std::size_t index, std::span<const filters::Quat> q_SegToF) const;

  std::vector<std::optional<std::size_t>> parent_;
  std::vector<Eigen::Vector3d> bone_Seg_;    ///< origin → end, segment frame
  std::vector<Eigen::Vector3d> offset_Par_;  ///< origin in the parent's frame (a root: in F)
  bool floor_;
};

}  // namespace mocap::server
