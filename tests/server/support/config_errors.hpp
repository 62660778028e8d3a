// SPDX-License-Identifier: MIT
// What the configuration and calibration tests ask of a ConfigErrors: which errors a load threw, and
// whether one of them is at a given line and key and reads "SOURCE:LINE: KEY: message".
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mocap/server/config.hpp"

namespace mocap::test {

/// The errors `load()` throws as ConfigErrors; none when it returns. Any other exception escapes, so the
/// test fails with it.
template <class Load>
std::vector<server::ConfigError> errors_of(Load&& load) {
  try {
    load();
  } catch (const server::ConfigErrors& e) {
    return e.errors();
  }
  return {};
}

/// Success when one of `errors` is at `line` with `key`, its message contains `part`, and its text is
/// "SOURCE:LINE: KEY: message" (without "LINE:" when `line` is 0, without "KEY: " when `key` is empty).
inline ::testing::AssertionResult has_error(const std::vector<server::ConfigError>& errors,
                                            const std::string& source, int line, const std::string& key,
                                            const std::string& part) {
  std::string all;
  for (const auto& e : errors) {
    all += e.text() + "\n";
    if (e.line != line || e.key != key || e.message.find(part) == std::string::npos) continue;
    const std::string want = source + ":" + (line > 0 ? std::to_string(line) + ":" : "") + " " +
                             (key.empty() ? "" : key + ": ") + e.message;
    if (e.file != source || e.text() != want) {
      return ::testing::AssertionFailure() << "error reads '" << e.text() << "', expected '" << want << "'";
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "no error at line " << line << " with key '" << key << "' containing '" << part << "'; got "
         << (all.empty() ? "none\n" : ":\n" + all);
}

}  // namespace mocap::test
