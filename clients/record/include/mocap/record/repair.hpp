// SPDX-License-Identifier: MIT
// mocap-record --repair: a recording cut short (kill -9 while a write(2) was copying pages, a power cut) may
// end in a torn last line. Repair cuts the file after its last newline and, in a BVH, sets `Frames:` to the
// frame lines then in the file, so a CSV reader and every BVH importer accept it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>

namespace mocap::record {

/// The file is not a recording mocap-record can repair (no complete line; a BVH without its MOTION header
/// or with a `Frames:` field of another width than mocap-record writes).
class RepairError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Repaired {
  std::uint64_t cut_bytes = 0;          ///< bytes after the last newline, removed
  std::optional<std::uint64_t> frames;  ///< a BVH: the frames it holds now
  bool frames_rewritten = false;        ///< a BVH whose `Frames:` said another number
};

/// Repairs `path` in place (a BVH if it starts with "HIERARCHY", else a CSV) and syncs it. Throws
/// RepairError for a file it cannot repair, RecordError when reading or writing fails.
Repaired repair_recording(const std::filesystem::path& path);

}  // namespace mocap::record
