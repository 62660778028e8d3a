// SPDX-License-Identifier: MIT
// Where ROS 2's message types (idl/ros2, README.md "ROS 2") meet the filters' and the server's own, for
// mocapd's ROS 2 inputs and for mocap-ros2.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "Imu_.h"
#include "MagneticField_.h"
#include "Quaternion_.h"
#include "Time_.h"
#include "Vector3_.h"
#include "mocap/filters/conventions.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::server {

namespace ros2 {
using Time = builtin_interfaces::msg::dds_::Time_;
using Vector3 = geometry_msgs::msg::dds_::Vector3_;
using Quaternion = geometry_msgs::msg::dds_::Quaternion_;
using Imu = sensor_msgs::msg::dds_::Imu_;
using MagneticField = sensor_msgs::msg::dds_::MagneticField_;
}  // namespace ros2

/// Nanoseconds (of any clock) as builtin_interfaces/Time: sec rounded down, nanosec in [0, 1e9). Instants
/// beyond int32 seconds (year 2038) are clamped to its range.
ros2::Time to_ros2_time(std::int64_t ns);
/// sec * 1e9 + nanosec. A nanosec of 1e9 or more (not a valid Time) is taken as it is: the ingest checks
/// judge the stamps that result.
std::int64_t from_ros2(const ros2::Time& time);

ros2::Vector3 to_ros2(const Eigen::Vector3d& v);
Eigen::Vector3d from_ros2(const ros2::Vector3& v);
/// x, y, z, w (ROS order) from filters::Quat (w first).
ros2::Quaternion to_ros2(const filters::Quat& q);

/// The sample an Imu message holds: its stamp, angular_velocity (rad/s) and linear_acceleration (m/s²),
/// no magnetometer. Its orientation is not used (mocapd estimates its own). A covariance whose element 0 is
/// -1 says the driver has no such measurement: that vector is NaN, which the ingest checks reject.
filters::ImuSample from_ros2(const ros2::Imu& imu);

/// sensor_msgs/MagneticField is in tesla; mocapd's magnetometer samples are in µT like mocap-sim's and
/// BROAD's (the filters use only its direction and relative norm, so the unit is for people and logs).
inline constexpr double kMicroteslaPerTesla = 1e6;

/// A MagneticField's vector in µT (the message is in tesla).
Eigen::Vector3d magnetic_field_uT(const ros2::MagneticField& field);

}  // namespace mocap::server
