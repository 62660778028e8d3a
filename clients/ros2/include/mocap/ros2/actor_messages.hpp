// SPDX-License-Identifier: MIT
// What mocap-ros2 publishes for one actor (docs/ros2.md), from the configuration and mocapd's
// skeleton frames; no DDS entity, so it is tested without one.
//
// Frames (REP-103: x forward, y left, z up):
// - `<actor>/world`: mocapd's skeleton frame F (docs/skeleton.md) in REP-103 axes. With earth_frame: enu,
//   F itself: ENU turned about up so that x is the pelvis's forward at the last calibration, z up. With
//   earth_frame: ned, F is turned 180° about x (x kept, y and z reversed) to make it so.
// - `<actor>/<segment>`: the segment frame (x forward, y left, z up in the N-pose), origin at its proximal
//   joint. /tf: its parent's frame (a root: world) -> it, translation = the segment's offset in the parent
//   (a root: its position in world), rotation = the joint (a root: its orientation).
// - `<actor>/<segment>/end`: the distal end of its bone, on /tf_static: translation = direction × length
//   in the segment frame, no rotation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "Imu_.h"
#include "JointState_.h"
#include "SegmentState.h"
#include "TFMessage_.h"
#include "mocap/filters/conventions.hpp"
#include "mocap/server/config.hpp"

namespace mocap::ros2 {

using TFMessage = tf2_msgs::msg::dds_::TFMessage_;
using JointState = sensor_msgs::msg::dds_::JointState_;
using Imu = sensor_msgs::msg::dds_::Imu_;
using Time = builtin_interfaces::msg::dds_::Time_;

/// The three degrees of freedom of every joint, in JointState order: ZYX angles of the joint quaternion
/// (docs/skeleton.md, "Joint angles"): pitch (about y), roll (about x), yaw (about z).
inline constexpr const char* kJointAxes[] = {"flexion", "abduction", "rotation"};

class ActorMessages {
 public:
  /// The messages of `actor` of `config` (its earth frame). Throws std::invalid_argument when the actor or a
  /// segment cannot be part of a ROS 2 topic name.
  ActorMessages(const server::ServerConfig& config, const server::ActorConfig& actor);

  [[nodiscard]] const std::string& world_frame() const { return world_frame_; }
  [[nodiscard]] const std::string& frame(std::size_t segment) const { return frames_[segment]; }
  /// DDS topics: rt/<actor>/joint_states and rt/<actor>/<segment>/imu.
  [[nodiscard]] const std::string& joint_states_topic() const { return joint_states_topic_; }
  [[nodiscard]] const std::string& imu_topic(std::size_t segment) const { return imu_topics_[segment]; }
  [[nodiscard]] std::size_t size() const { return frames_.size(); }

  /// Whether `frame` holds this actor's segments, in the configuration's order.
  [[nodiscard]] bool matches(const mocap::SkeletonFrame& frame) const;
  /// Whether a segment of a frame is published: calibrated and with an estimate.
  [[nodiscard]] static bool published(const mocap::SegmentState& segment);

  /// Every bone's end, for /tf_static (one message, stamped `stamp`).
  [[nodiscard]] TFMessage tf_static(const Time& stamp) const;
  /// The transforms of the published segments of `frame` (which matches()).
  void tf(const mocap::SkeletonFrame& frame, const Time& stamp, TFMessage& out) const;
  /// Three joints per segment (`<segment>_<axis>`, kJointAxes), radians, of every segment; a segment not
  /// published() keeps the angles of its last estimate.
  void joint_state(const mocap::SkeletonFrame& frame, const Time& stamp, JointState& out) const;
  /// The estimated orientation of segment `index` (segment -> world) in frame `<actor>/<segment>`; no
  /// angular velocity or acceleration (their covariances' element 0 is -1, as sensor_msgs/Imu says).
  void imu(const mocap::SegmentState& segment, std::size_t index, const Time& stamp, Imu& out) const;

 private:
  /// segment -> F into segment -> world.
  [[nodiscard]] filters::Quat to_world(const filters::Quat& q_SegToF) const;

  std::string world_frame_;
  std::string joint_states_topic_;
  std::vector<std::string> names_;
  std::vector<std::string> frames_;
  std::vector<std::string> parent_frames_;  ///< world for a root
  std::vector<bool> root_;
  std::vector<Eigen::Vector3d> offsets_;  ///< origin in the parent's frame
  std::vector<Eigen::Vector3d> bones_;    ///< origin -> end, segment frame
  std::vector<std::string> imu_topics_;
  filters::Quat q_FtoWorld_;
};

}  // namespace mocap::ros2
