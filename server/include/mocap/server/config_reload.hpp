// SPDX-License-Identifier: MIT
// What a SIGHUP may change in a running mocapd, decided from the configuration printouts: the keys a
// reload applies without touching DDS or the skeleton (the reloadable rows of the key table,
// server/src/config/config_keys.cpp, and the filter parameters), and every other key that differs, which
// only a restart can change.
#pragma once

#include <string>
#include <vector>

#include "mocap/server/config.hpp"

namespace mocap::server {

struct ConfigReload {
  ServerConfig config;                    ///< the running configuration with the reloadable changes
  std::vector<std::string> applied;       ///< "KEY = NEW (was OLD)" per reloadable key that changed
  std::vector<std::string> need_restart;  ///< "KEY = NEW (running OLD)" per other key that differs
};

/// Copies into `running` what a reload may change from `loaded`, in place (so pointers into `running`'s
/// segments stay valid): the reloadable keys of the key table and, while the segments are the same list
/// (same names and sensors), the default and every segment's filter parameters.
void take_reloadable(ServerConfig& running, const ServerConfig& loaded);

/// `loaded` is the file read again, with the same command-line overrides as `running`. Segment filters
/// are reloadable only while the segments stay the same list (same names and sensors); otherwise their
/// changes need a restart too.
[[nodiscard]] ConfigReload plan_reload(const ServerConfig& running, const ServerConfig& loaded);

}  // namespace mocap::server
