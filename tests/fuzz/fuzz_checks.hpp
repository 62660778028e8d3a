// SPDX-License-Identifier: MIT
// What every fuzz target asserts: a broken property stops the run (libFuzzer keeps the input), and a
// loader's ConfigErrors are well formed.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "mocap/server/config.hpp"

namespace mocap::fuzz {

/// Aborts with `what` unless `ok`: libFuzzer then reports the input as a crash.
inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

/// At most 100 errors and the note that more were left out, each from `source`, one line, with a message.
inline void require_well_formed(const server::ConfigErrors& e, const std::string& source) {
  require(!e.errors().empty() && e.errors().size() <= 101, "error count");
  for (const auto& error : e.errors()) {
    require(error.file == source && error.line >= 0 && !error.message.empty(), "a malformed error");
    require(error.text().find('\n') == std::string::npos, "an error of more than one line");
  }
}

}  // namespace mocap::fuzz
