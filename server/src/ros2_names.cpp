// SPDX-License-Identifier: MIT
#include "mocap/server/ros2_names.hpp"

namespace mocap::server {

namespace {

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/// ROS 2 topic names end up in DDS topic names, which Fast DDS limits to 255 characters with "rt/".
constexpr std::size_t kMaxTopicLength = 252;

}  // namespace

std::optional<std::string> ros2_token_problem(std::string_view token) {
  if (token.empty()) return "an empty name";
  if (token.front() >= '0' && token.front() <= '9') return "starts with a digit";
  for (const char c : token) {
    if (!is_name_char(c)) return "has a character other than letters, digits and _ (ROS 2 names)";
  }
  return std::nullopt;
}

std::optional<std::string> ros2_topic_problem(std::string_view name) {
  if (name.size() < 2 || name.front() != '/') return "expected a ROS 2 topic such as /imu/data";
  if (name.size() > kMaxTopicLength) return "longer than " + std::to_string(kMaxTopicLength) + " characters";
  std::string_view rest = name.substr(1);
  while (true) {
    const auto slash = rest.find('/');
    if (const auto problem = ros2_token_problem(rest.substr(0, slash))) {
      return "token '" + std::string(rest.substr(0, slash)) + "': " + *problem;
    }
    if (slash == std::string_view::npos) return std::nullopt;
    rest = rest.substr(slash + 1);
  }
}

std::string ros2_dds_topic(std::string_view name) {
  return "rt/" + std::string(name.substr(name.starts_with('/') ? 1 : 0));
}

}  // namespace mocap::server
