// SPDX-License-Identifier: MIT
// Test configurations made from the example files: every line through an edit, into a file of the test's.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace mocap::test {

/// Copies `source` to `out` line by line, each through `edit` (which may change it); returns `out`.
inline std::string rewrite_config(const std::filesystem::path& source, const std::filesystem::path& out,
                                  const std::function<void(std::string&)>& edit) {
  std::ifstream in(source);
  std::ofstream o(out);
  std::string line;
  while (std::getline(in, line)) {
    edit(line);
    o << line << '\n';
  }
  return out.string();
}

/// The QoS line of a topic (`  imu: {...}`) made reliable keep_all and deep: on a loaded machine (the test
/// command runs two tests at once on two cores) nothing is lost, so every run sees the same samples.
inline void make_lossless(std::string& topic_line) {
  topic_line =
      topic_line.substr(0, topic_line.find(':') + 1) +
      " { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }";
}

}  // namespace mocap::test
