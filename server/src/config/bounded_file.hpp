// SPDX-License-Identifier: MIT
// The one way mocapd reads a file that a configuration names (the configuration itself, an actor's file,
// the calibration file, the security files): bounded, so that no file can make reading it slow or large.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace mocap::server {

/// Far above any real file, low enough that no file can make reading it slow or large.
inline constexpr std::size_t kYamlMaxBytes = std::size_t{1} << 20;

/// A file's bytes, or why they cannot be had; ENOENT/ENOTDIR as `missing`.
struct FileBytes {
  std::string text;
  std::string error;
  bool missing = false;
};

/// Reads at most kYamlMaxBytes + 1 bytes of `path` (one more than any file mocapd takes, so that the caller
/// can tell a file that is too big): the way every file named by a configuration is read. A directory is an
/// error, a FIFO is opened without waiting for a writer, /dev/zero ends at the limit.
FileBytes read_bounded_file(const std::filesystem::path& path);

}  // namespace mocap::server
