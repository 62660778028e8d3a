// SPDX-License-Identifier: MIT
// What a mocapd announces about itself in DDS discovery (its participant's user data), and the rule that
// keeps a second daemon from serving beside the first: two daemons on one domain and partition must not
// share a server name (viewers would get two interleaved ServerStatus under one key), nor an actor unless
// both outputs are EXCLUSIVE (a hot standby pair: dds.ownership_strength on both). The later one refuses.
// An announcement is text from the network: read as hostile, names checked before use.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/server/config.hpp"

namespace mocap::server {

struct DaemonAnnouncement {
  std::string server;           ///< server.name
  std::string partition;        ///< dds.partition; empty: the default one
  bool exclusive = false;       ///< dds.ownership_strength is set
  std::int64_t started_ms = 0;  ///< wall clock, ms since the epoch: the earlier daemon stays
  std::string host;
  std::int64_t pid = 0;
  std::vector<std::string> actors;  ///< skeleton.name of each
};

/// `config`'s announcement as the daemon `pid` on `host`, started at `started_ms`.
[[nodiscard]] DaemonAnnouncement announcement_of(const ServerConfig& config, std::string host,
                                                 std::int64_t pid, std::int64_t started_ms);

/// The user data text of `a`: "mocapd" then one key=value per line.
[[nodiscard]] std::string announcement_text(const DaemonAnnouncement& a);
/// A mocapd's announcement read back; nullopt for another participant's user data or one that is not
/// well formed (a name that is not a valid name, a number that is not one).
[[nodiscard]] std::optional<DaemonAnnouncement> parse_announcement(std::string_view text);

/// Why the daemon announcing `mine` must not serve beside the one announcing `other`, naming the other's
/// host and process; nullopt when the two may run side by side, or when `other` is the one to yield.
[[nodiscard]] std::optional<std::string> duplicate_problem(const DaemonAnnouncement& mine,
                                                           const DaemonAnnouncement& other);

}  // namespace mocap::server
