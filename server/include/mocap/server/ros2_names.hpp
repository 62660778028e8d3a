// SPDX-License-Identifier: MIT
// ROS 2 names as they reach DDS (docs/ros2.md): a ROS topic /a/b is the DDS topic rt/a/b. Used by the
// configuration (mocapd's ros2: inputs) and by mocap-ros2 (its output topics); no DDS include.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace mocap::server {

/// What is wrong with `name` as a fully qualified ROS 2 topic name (/tokens of letters, digits and _
/// separated by single slashes, no token starting with a digit, no trailing slash), or nullopt.
std::optional<std::string> ros2_topic_problem(std::string_view name);

/// What is wrong with `token` as one token of a ROS 2 name (an actor or segment in a topic), or nullopt.
std::optional<std::string> ros2_token_problem(std::string_view token);

/// The DDS topic of the valid ROS 2 topic `name`: /imu/data -> rt/imu/data.
std::string ros2_dds_topic(std::string_view name);

}  // namespace mocap::server
