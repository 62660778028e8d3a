// SPDX-License-Identifier: MIT
// How a log line or a command result names the actor it is about.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace mocap::server {

/// "actor 'NAME': " in a daemon of several actors, before what a line or a result says of one; empty in a
/// daemon of one, whose lines and results name no actor.
inline std::string whose(std::string_view actor, std::size_t actors_in_daemon) {
  return actors_in_daemon > 1 ? "actor '" + std::string(actor) + "': " : "";
}

}  // namespace mocap::server
