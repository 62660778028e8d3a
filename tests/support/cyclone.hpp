// SPDX-License-Identifier: MIT
// The Cyclone DDS programs of the interop tests (tests/CMakeLists.txt, mocap_add_cyclone_program): how they
// are told to stay on loopback, and why one cannot run.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace mocap::test {

/// Cyclone DDS on loopback only, unicast discovery to 127.0.0.1 (toolchain.md §9): for CYCLONEDDS_URI.
inline constexpr const char* kCycloneUri =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

/// Why a Cyclone DDS program (its path, empty when it was not built) cannot run, or nullopt.
inline std::optional<std::string> cyclone_program_missing(std::string_view exe) {
  if (exe.empty())
    return "Cyclone DDS not found when configuring: apt-get install cyclonedds-dev cyclonedds-tools "
           "(scripts/install-deps.sh), then configure again";
  return std::nullopt;
}

}  // namespace mocap::test
