// SPDX-License-Identifier: MIT
// Tests that need data or a tool beside the checkout (the BROAD trials, python3): where it is missing they
// skip with a message saying how to get it, except under CI=true, where a missing requirement is a failure
// (a skipped test must never count as passed there).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace mocap::test {

/// The BROAD trials: $MOCAP_BROAD_DIR, or ../shared/data/broad beside the checkout.
inline std::filesystem::path broad_dir() {
  const char* env = std::getenv("MOCAP_BROAD_DIR");
  return env != nullptr && *env != '\0' ? std::filesystem::path(env)
                                        : std::filesystem::path(MOCAP_BROAD_DIR_DEFAULT);
}

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

/// Why the BROAD trial `file` (a name in broad_dir(); empty: the folder itself) cannot be used, or nullopt.
inline std::optional<std::string> broad_missing(const std::string& file = {}) {
  const auto path = file.empty() ? broad_dir() : broad_dir() / file;
  if (std::filesystem::exists(path)) return std::nullopt;
  return "BROAD data not found at " + path.string() +
         ": the trials are in ../shared/data/broad beside the checkout (CC-BY-4.0, "
         "../shared/data/broad/README.md); or set MOCAP_BROAD_DIR to a folder of them";
}

}  // namespace mocap::test

/// Skips the current test (or fixture SetUp) with `why` when it holds a reason, or fails it under CI=true.
#define MOCAP_REQUIRE(why)                                               \
  do {                                                                   \
    if (const std::optional<std::string> mocap_why_ = (why)) {           \
      if (::mocap::test::in_ci()) FAIL() << *mocap_why_ << " (CI=true)"; \
      GTEST_SKIP() << *mocap_why_;                                       \
    }                                                                    \
  } while (false)
