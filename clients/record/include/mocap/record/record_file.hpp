// SPDX-License-Identifier: MIT
// A recording's file on disk: text is appended in whole records (rows, BVH frames) and written with
// write(2) when flushed, so a process killed at any instant (kill -9) leaves only whole records, never a
// torn line; a fixed-width field written earlier (the BVH frame count) can be rewritten in place.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mocap::record {

/// A file could not be created or written; what() names it and says why.
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RecordFile {
 public:
  enum class Mode {
    kReplace,  ///< an operator's --out, or a take's CSV that take_files() claimed: replaced
    kNew,      ///< a take's file: never replaces anything (the caller picks a free name)
  };

  /// Creates `path` at once, so an unwritable path fails before anything is recorded.
  RecordFile(std::filesystem::path path, Mode mode);
  /// Writes what is pending and closes; errors are swallowed here (call close() to see them).
  ~RecordFile();
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;

  /// Queues whole records; nothing reaches the file before flush().
  void append(std::string_view text) { pending_ += text; }
  /// Bytes appended so far, pending or written: the offset of the next append.
  [[nodiscard]] std::uint64_t size() const { return written_ + pending_.size(); }
  /// Writes what is pending (to the kernel: it survives the process, not a power cut).
  void flush();
  /// Rewrites bytes already flushed at `offset` (same length as what is there).
  void overwrite(std::uint64_t offset, std::string_view text);
  /// flush(), fsync(2) and close; the file is complete on disk.
  void close();

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(const char* what) const;

  std::filesystem::path path_;
  int fd_ = -1;
  std::string pending_;
  std::uint64_t written_ = 0;
};

}  // namespace mocap::record
