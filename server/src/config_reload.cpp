// SPDX-License-Identifier: MIT
#include "mocap/server/config_reload.hpp"

#include <algorithm>
#include <map>

#include "config/config_keys.hpp"

namespace mocap::server {

namespace {

bool same_segments(const SkeletonConfig& a, const SkeletonConfig& b) {
  return std::equal(a.segments.begin(), a.segments.end(), b.segments.begin(), b.segments.end(),
                    [](const SegmentConfig& x, const SegmentConfig& y) {
                      return x.name == y.name && x.sensor == y.sensor;
                    });
}

/// describe_config() as key → value.
std::map<std::string, std::string> described(const ServerConfig& config) {
  std::map<std::string, std::string> out;
  for (const std::string& line : describe_config(config)) {
    const auto eq = line.find(" = ");
    out[line.substr(0, eq)] = eq == std::string::npos ? "" : line.substr(eq + 3);
  }
  return out;
}

/// "KEY = NEW (WORD OLD)" for every key whose value differs between `from` and `to`.
std::vector<std::string> differences(const ServerConfig& from, const ServerConfig& to, const char* word) {
  const auto a = described(from);
  const auto b = described(to);
  std::vector<std::string> out;
  for (const auto& [key, value] : b) {
    const auto it = a.find(key);
    if (it == a.end()) {
      out.push_back(key + " = " + value + " (" + word + " absent)");
    } else if (it->second != value) {
      out.push_back(key + " = " + value + " (" + word + " " + it->second + ")");
    }
  }
  for (const auto& [key, value] : a) {
    if (!b.contains(key)) out.push_back(key + " absent (" + word + " " + value + ")");
  }
  return out;
}

}  // namespace

void take_reloadable(ServerConfig& running, const ServerConfig& loaded) {
  copy_reloadable(server_keys(), running, loaded);
  copy_reloadable(ingest_keys(), running.ingest, loaded.ingest);
  if (running.actors.size() != loaded.actors.size()) return;
  for (std::size_t a = 0; a < running.actors.size(); ++a) {
    if (!same_segments(running.actors[a].skeleton, loaded.actors[a].skeleton)) return;
  }
  running.filter = loaded.filter;
  for (std::size_t a = 0; a < running.actors.size(); ++a) {
    auto& segments = running.actors[a].skeleton.segments;
    for (std::size_t i = 0; i < segments.size(); ++i)
      segments[i].filter = loaded.actors[a].skeleton.segments[i].filter;
  }
}

ConfigReload plan_reload(const ServerConfig& running, const ServerConfig& loaded) {
  ConfigReload r{running, {}, {}};
  take_reloadable(r.config, loaded);
  r.applied = differences(running, r.config, "was");
  r.need_restart = differences(r.config, loaded, "running");
  return r;
}

}  // namespace mocap::server
