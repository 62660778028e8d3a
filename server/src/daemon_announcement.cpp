// SPDX-License-Identifier: MIT
#include "mocap/server/daemon_announcement.hpp"

#include <algorithm>
#include <charconv>
#include <tuple>

#include "mocap/text/names.hpp"

namespace mocap::server {

namespace {

constexpr std::string_view kMagic = "mocapd";

std::optional<std::int64_t> number_of(std::string_view text) {
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

/// `text` if it is a valid name (empty allowed where `may_be_empty`).
std::optional<std::string> name_of(std::string_view text, bool may_be_empty) {
  if (text.empty()) return may_be_empty ? std::optional<std::string>("") : std::nullopt;
  if (text::name_problem(text, text::kNameLength)) return std::nullopt;
  return std::string(text);
}

/// The other daemon as the message names it.
std::string who(const DaemonAnnouncement& other) {
  return "mocapd '" + other.server + "' (process " + std::to_string(other.pid) + " on host '" + other.host +
         "')";
}

}  // namespace

DaemonAnnouncement announcement_of(const ServerConfig& config, std::string host, std::int64_t pid,
                                   std::int64_t started_ms) {
  DaemonAnnouncement a{config.name,
                       config.transport.partition,
                       config.ownership_strength.has_value(),
                       started_ms,
                       std::move(host),
                       pid,
                       {}};
  for (const auto& actor : config.actors) a.actors.push_back(actor.skeleton.name);
  return a;
}

std::string announcement_text(const DaemonAnnouncement& a) {
  std::string out(kMagic);
  const auto field = [&](std::string_view key, const std::string& value) {
    out += '\n';
    out += key;
    out += '=';
    out += value;
  };
  field("server", a.server);
  field("partition", a.partition);
  field("exclusive", a.exclusive ? "1" : "0");
  field("started_ms", std::to_string(a.started_ms));
  field("host", a.host);
  field("pid", std::to_string(a.pid));
  for (const auto& actor : a.actors) field("actor", actor);
  return out;
}

std::optional<DaemonAnnouncement> parse_announcement(std::string_view text) {
  std::size_t at = text.find('\n');
  if (text.substr(0, at) != kMagic) return std::nullopt;
  DaemonAnnouncement a;
  bool has_server = false;
  while (at != std::string_view::npos) {
    const std::size_t start = at + 1;
    at = text.find('\n', start);
    const std::string_view line = text.substr(start, at == std::string_view::npos ? at : at - start);
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) return std::nullopt;
    const std::string_view key = line.substr(0, eq);
    const std::string_view value = line.substr(eq + 1);
    if (key == "server") {
      auto name = name_of(value, false);
      if (!name) return std::nullopt;
      a.server = std::move(*name);
      has_server = true;
    } else if (key == "partition" || key == "host" || key == "actor") {
      auto name = name_of(value, key != "actor");
      if (!name) return std::nullopt;
      if (key == "partition") a.partition = std::move(*name);
      if (key == "host") a.host = std::move(*name);
      if (key == "actor") a.actors.push_back(std::move(*name));
    } else if (key == "exclusive") {
      if (value != "0" && value != "1") return std::nullopt;
      a.exclusive = value == "1";
    } else if (key == "started_ms" || key == "pid") {
      const auto number = number_of(value);
      if (!number) return std::nullopt;
      (key == "pid" ? a.pid : a.started_ms) = *number;
    }  // a key of a later version: ignored
  }
  if (!has_server) return std::nullopt;
  return a;
}

std::optional<std::string> duplicate_problem(const DaemonAnnouncement& mine,
                                             const DaemonAnnouncement& other) {
  if (other.partition != mine.partition) return std::nullopt;
  // The later daemon yields; two started in the same millisecond are ordered by host and process.
  if (std::tie(other.started_ms, other.host, other.pid) > std::tie(mine.started_ms, mine.host, mine.pid))
    return std::nullopt;
  if (other.server == mine.server)
    return "another " + who(other) + " already serves '" + mine.server +
           "' on this domain and partition: stop it first, or give this one its own server.name";
  if (mine.exclusive && other.exclusive) return std::nullopt;
  for (const auto& actor : mine.actors) {
    if (std::find(other.actors.begin(), other.actors.end(), actor) != other.actors.end())
      return "another " + who(other) + " already publishes actor '" + actor +
             "' on this domain and partition: stop it first, or make the two a hot standby pair "
             "(dds.ownership_strength on both)";
  }
  return std::nullopt;
}

}  // namespace mocap::server
