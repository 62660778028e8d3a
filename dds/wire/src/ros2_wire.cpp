// SPDX-License-Identifier: MIT
#include "mocap/wire/ros2_wire.hpp"

#include <algorithm>
#include <limits>

namespace mocap::server {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

/// A covariance matrix whose element 0 is -1: "no estimate of this data element" (sensor_msgs/Imu).
bool absent(const std::array<double, 9>& covariance) { return covariance[0] == -1.0; }

}  // namespace

ros2::Time to_ros2_time(std::int64_t ns) {
  std::int64_t sec = ns / kNsPerS;
  std::int64_t nanosec = ns % kNsPerS;
  if (nanosec < 0) {
    nanosec += kNsPerS;
    --sec;
  }
  constexpr std::int64_t kMin = std::numeric_limits<std::int32_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  ros2::Time time;
  time.sec_(static_cast<std::int32_t>(std::clamp(sec, kMin, kMax)));
  time.nanosec_(sec < kMin   ? 0U
                : sec > kMax ? static_cast<std::uint32_t>(kNsPerS - 1)
                             : static_cast<std::uint32_t>(nanosec));
  return time;
}

std::int64_t from_ros2(const ros2::Time& time) {
  return static_cast<std::int64_t>(time.sec_()) * kNsPerS + static_cast<std::int64_t>(time.nanosec_());
}

ros2::Vector3 to_ros2(const Eigen::Vector3d& v) {
  ros2::Vector3 out;
  out.x_(v.x());
  out.y_(v.y());
  out.z_(v.z());
  return out;
}

Eigen::Vector3d from_ros2(const ros2::Vector3& v) { return {v.x_(), v.y_(), v.z_()}; }

ros2::Quaternion to_ros2(const filters::Quat& q) {
  ros2::Quaternion out;
  out.w_(q(0));
  out.x_(q(1));
  out.y_(q(2));
  out.z_(q(3));
  return out;
}

filters::ImuSample from_ros2(const ros2::Imu& imu) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  filters::ImuSample sample;
  sample.stamp_ns = from_ros2(imu.header_().stamp_());
  sample.gyr_S = absent(imu.angular_velocity_covariance_()) ? Eigen::Vector3d::Constant(kNaN)
                                                            : from_ros2(imu.angular_velocity_());
  sample.acc_S = absent(imu.linear_acceleration_covariance_()) ? Eigen::Vector3d::Constant(kNaN)
                                                               : from_ros2(imu.linear_acceleration_());
  return sample;
}

Eigen::Vector3d magnetic_field_uT(const ros2::MagneticField& field) {
  return from_ros2(field.magnetic_field_()) * kMicroteslaPerTesla;
}

}  // namespace mocap::server
