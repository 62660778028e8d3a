// SPDX-License-Identifier: MIT
#include "mocap/ros2/actor_messages.hpp"

#include <stdexcept>
#include <variant>

#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/server/ros2_names.hpp"
#include "mocap/text/names.hpp"
#include "mocap/wire/ros2_wire.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::ros2 {

namespace {

using server::from_wire;
using server::to_ros2;
using server::view;

std::string checked_token(const std::string& name, const char* what) {
  if (const auto problem = server::ros2_token_problem(name)) {
    throw std::invalid_argument(std::string(what) + " '" + text::escaped(name) +
                                "' cannot be part of a ROS 2 topic name: " + *problem);
  }
  return name;
}

filters::EarthFrame earth_frame(const filters::FilterParams& params) {
  return std::visit([](const auto& p) { return p.earth_frame; }, params);
}

geometry_msgs::msg::dds_::TransformStamped_ transform(const Time& stamp, const std::string& parent,
                                                      const std::string& child, const Eigen::Vector3d& t,
                                                      const filters::Quat& q) {
  geometry_msgs::msg::dds_::TransformStamped_ out;
  out.header_().stamp_(stamp);
  out.header_().frame_id_(parent);
  out.child_frame_id_(child);
  out.transform_().translation_(to_ros2(t));
  out.transform_().rotation_(to_ros2(q));
  return out;
}

}  // namespace

ActorMessages::ActorMessages(const server::ServerConfig& config, const server::ActorConfig& actor_config)
    // REP-103 from F: nothing for ENU; for NED, 180° about x (w, x, y, z).
    : q_FtoWorld_(earth_frame(config.filter) == filters::EarthFrame::kNed ? filters::Quat(0, 1, 0, 0)
                                                                          : filters::Quat(1, 0, 0, 0)) {
  const std::string actor = checked_token(actor_config.skeleton.name, "actor");
  world_frame_ = actor + "/world";
  joint_states_topic_ = server::ros2_dds_topic("/" + actor + "/joint_states");
  for (const auto& segment : actor_config.skeleton.segments) {
    names_.push_back(checked_token(segment.name, "segment"));
    frames_.push_back(actor + "/" + segment.name);
    root_.push_back(segment.parent.empty());
    parent_frames_.push_back(segment.parent.empty() ? world_frame_ : actor + "/" + segment.parent);
    offsets_.push_back(segment.offset);
    bones_.push_back(segment.direction * segment.length);
    imu_topics_.push_back(server::ros2_dds_topic("/" + actor + "/" + segment.name + "/imu"));
  }
}

bool ActorMessages::matches(const mocap::SkeletonFrame& frame) const {
  if (frame.segments().size() != names_.size()) return false;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (view(frame.segments()[i].segment()) != names_[i]) return false;
  }
  return true;
}

bool ActorMessages::published(const mocap::SegmentState& segment) {
  return segment.calibrated() && segment.health() != mocap::SEGMENT_INITIALISING;
}

filters::Quat ActorMessages::to_world(const filters::Quat& q_SegToF) const {
  return filters::quat_mul(q_FtoWorld_, q_SegToF);
}

TFMessage ActorMessages::tf_static(const Time& stamp) const {
  TFMessage out;
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    out.transforms_().push_back(transform(stamp, frames_[i], frames_[i] + "/end", bones_[i], {1, 0, 0, 0}));
  }
  return out;
}

void ActorMessages::tf(const mocap::SkeletonFrame& frame, const Time& stamp, TFMessage& out) const {
  out.transforms_().clear();
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const mocap::SegmentState& s = frame.segments()[i];
    if (!published(s)) continue;
    if (root_[i]) {
      const Eigen::Vector3d position = filters::rotate(q_FtoWorld_, from_wire(s.position()));
      out.transforms_().push_back(
          transform(stamp, parent_frames_[i], frames_[i], position, to_world(from_wire(s.orientation()))));
    } else {
      out.transforms_().push_back(
          transform(stamp, parent_frames_[i], frames_[i], offsets_[i], from_wire(s.joint())));
    }
  }
}

void ActorMessages::joint_state(const mocap::SkeletonFrame& frame, const Time& stamp, JointState& out) const {
  out.header_().stamp_(stamp);
  out.header_().frame_id_("");
  if (out.name_().empty()) {
    for (const auto& name : names_) {
      for (const char* axis : kJointAxes) out.name_().push_back(name + "_" + axis);
    }
  }
  out.position_().clear();
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const mocap::SegmentState& s = frame.segments()[i];
    // A root's joint is its orientation in F: its angles are taken in world (the same for ENU).
    const filters::EulerZyx e =
        root_[i] ? filters::to_euler(to_world(from_wire(s.orientation())))
                 : filters::EulerZyx{s.joint_euler().roll(), s.joint_euler().pitch(), s.joint_euler().yaw()};
    out.position_().insert(out.position_().end(), {e.pitch, e.roll, e.yaw});
  }
}

void ActorMessages::imu(const mocap::SegmentState& segment, std::size_t index, const Time& stamp,
                        Imu& out) const {
  out.header_().stamp_(stamp);
  out.header_().frame_id_(frames_[index]);
  out.orientation_(to_ros2(to_world(from_wire(segment.orientation()))));
  out.orientation_covariance_().fill(0.0);  // unknown
  out.angular_velocity_covariance_().fill(0.0);
  out.angular_velocity_covariance_()[0] = -1.0;
  out.linear_acceleration_covariance_().fill(0.0);
  out.linear_acceleration_covariance_()[0] = -1.0;
}

}  // namespace mocap::ros2
