// SPDX-License-Identifier: MIT
// What the DDS-Security process tests share: the replay configuration over UDP with names that no other
// traffic on lo carries.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>

#include "dds_test_support.hpp"
#include "security_test_support.hpp"

namespace mocap::test {

// Names no other traffic on lo carries: the first segment and sensor of replay_yaml().
inline const std::string kSegment = "forearm-7b2d5f";
inline const std::string kSensor = "wrist-4e9a1c";

/// config/broad_replay.yaml over UDP on 127.0.0.1 (the default whitelist and initial peer), its first
/// segment and sensor renamed kSegment and kSensor (the second stays imu2 on broad2).
inline std::string replay_yaml() {
  std::istringstream in(text_of(kReplayConfig));
  std::string out;
  std::string line;
  const std::string first = "{ name: imu, sensor: broad,";
  while (std::getline(in, line)) {
    if (line == "  transport: shm") line = "  transport: udp";
    if (const auto at = line.find(first); at != std::string::npos) {
      line.replace(at, first.size(), "{ name: " + kSegment + ", sensor: " + kSensor + ",");
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace mocap::test
