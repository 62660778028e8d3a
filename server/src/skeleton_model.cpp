// SPDX-License-Identifier: MIT
#include "mocap/server/skeleton_model.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <string>

#include "mocap/filters/quaternion.hpp"

namespace mocap::server {

SkeletonModel::SkeletonModel(const SkeletonConfig& config) : floor_(config.floor) {
  std::map<std::string, std::size_t, std::less<>> by_name;
  for (const auto& seg : config.segments) {
    const auto it = by_name.find(seg.parent);
    parent_.push_back(it != by_name.end() ? std::optional<std::size_t>(it->second) : std::nullopt);
    bone_Seg_.push_back(seg.direction * seg.length);
    offset_Par_.push_back(seg.offset);
    by_name.emplace(seg.name, parent_.size() - 1);
  }
}

double SkeletonModel::forward_kinematics(std::span<const filters::Quat> q_SegToF,
                                         std::span<BonePlacement> out) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < size(); ++i) {
    const auto p = parent_[i];
    out[i].origin =
        p ? Eigen::Vector3d(out[*p].origin + filters::rotate(q_SegToF[*p], offset_Par_[i])) : offset_Par_[i];
    out[i].end = out[i].origin + filters::rotate(q_SegToF[i], bone_Seg_[i]);
    lowest = std::min({lowest, out[i].origin.z(), out[i].end.z()});
  }
  if (!floor_ || size() == 0) return 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    out[i].origin.z() -= lowest;
    out[i].end.z() -= lowest;
  }
  return -lowest;
}

Eigen::Vector3d SkeletonModel::origin(std::size_t index, std::span<const filters::Quat> q_SegToF) const {
  const auto p = parent_[index];
  if (!p) return offset_Par_[index];
  return origin(*p, q_SegToF) + filters::rotate(q_SegToF[*p], offset_Par_[index]);
}

BonePlacement SkeletonModel::place(std::size_t index, std::span<const filters::Quat> q_SegToF,
                                   double z_shift) const {
  BonePlacement b;
  b.origin = origin(index, q_SegToF);
  b.end = b.origin + filters::rotate(q_SegToF[index], bone_Seg_[index]);
  b.origin.z() += z_shift;
  b.end.z() += z_shift;
  return b;
}

filters::Quat SkeletonModel::joint(std::size_t index, std::span<const filters::Quat> q_SegToF) const {
  const auto p = parent_[index];
  return p ? filters::canonical(filters::quat_mul(filters::quat_conj(q_SegToF[*p]), q_SegToF[index]))
           : q_SegToF[index];
}

}  // namespace mocap::server
