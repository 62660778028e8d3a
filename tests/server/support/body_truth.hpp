// SPDX-License-Identifier: MIT
// Ground truth for the skeleton and calibration tests: the example actor's configuration
// (config/full_body.yaml), the simulator's segments (BodyMotion) in that configuration's order, and
// rotations written out from cos/sin, independently of the library under test.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/clients/body_motion.hpp"
#include "mocap/server/config.hpp"
#include "quat_matchers.hpp"

namespace mocap::test {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Rotation by `angle_rad` about `axis` (any length), [w, x, y, z].
inline Quat axis_angle(const Eigen::Vector3d& axis, double angle_rad) {
  const Eigen::Vector3d u = axis.normalized();
  const double s = std::sin(0.5 * angle_rad);
  return Quat(std::cos(0.5 * angle_rad), s * u.x(), s * u.y(), s * u.z());
}
inline Quat rot_x(double angle_rad) { return axis_angle(Eigen::Vector3d::UnitX(), angle_rad); }
inline Quat rot_y(double angle_rad) { return axis_angle(Eigen::Vector3d::UnitY(), angle_rad); }
inline Quat rot_z(double angle_rad) { return axis_angle(Eigen::Vector3d::UnitZ(), angle_rad); }

/// v turned by the unit quaternion q, through Eigen's own quaternion (not the library's rotate()).
inline Eigen::Vector3d turned(const Quat& q, const Eigen::Vector3d& v) {
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)) * v;
}

/// An angle in (−π, π].
inline double wrap_angle(double a) {
  const double w = std::remainder(a, 2.0 * std::numbers::pi);
  return w <= -std::numbers::pi ? w + 2.0 * std::numbers::pi : w;
}

inline std::string full_body_path() { return std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml"; }

inline std::string full_body_text() {
  std::ifstream in(full_body_path());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline server::ServerConfig full_body_config() { return server::load_config(full_body_path()); }

/// Index of the segment called `name` in `skeleton` (ADD_FAILURE and 0 if there is none).
inline std::size_t segment_index(const server::SkeletonConfig& skeleton, std::string_view name) {
  for (std::size_t i = 0; i < skeleton.segments.size(); ++i) {
    if (skeleton.segments[i].name == name) return i;
  }
  ADD_FAILURE() << "no segment '" << name << "'";
  return 0;
}

/// The simulator's truth at one instant, indexed like `skeleton.segments`.
struct BodyTruth {
  std::vector<Quat> q_SegToE;
  std::vector<Eigen::Vector3d> p_E;       ///< origin (proximal joint), m
  std::vector<Eigen::Vector3d> bone_Seg;  ///< origin → distal end in the segment frame, m
};

inline BodyTruth body_truth(const clients::BodyMotion& body, const server::SkeletonConfig& skeleton,
                            double t_s) {
  const auto poses = body.poses(t_s);
  BodyTruth truth;
  for (const auto& seg : skeleton.segments) {
    const std::optional<std::size_t> k = clients::BodyMotion::segment_index(seg.name);
    if (!k) {
      ADD_FAILURE() << "segment '" << seg.name << "' is not the simulator's";
      return {};
    }
    truth.q_SegToE.push_back(poses[*k].q_SegToE);
    truth.p_E.push_back(poses[*k].p_E);
    truth.bone_Seg.push_back(body.bone_Seg(*k));
  }
  return truth;
}

}  // namespace mocap::test
