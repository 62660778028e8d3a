// SPDX-License-Identifier: MIT
// Topic names: the single source for the server, the clients and the tests.
#pragma once

namespace mocap::dds {

inline constexpr const char* kImuTopic = "mocap/imu";
inline constexpr const char* kSegmentTopic = "mocap/segment";
inline constexpr const char* kSkeletonTopic = "mocap/skeleton";
inline constexpr const char* kStatusTopic = "mocap/status";
inline constexpr const char* kCommandTopic = "mocap/command";

}  // namespace mocap::dds
