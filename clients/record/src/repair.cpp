// SPDX-License-Identifier: MIT
#include "mocap/record/repair.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <string>
#include <string_view>

#include "mocap/record/bvh.hpp"
#include "mocap/record/record_file.hpp"

namespace mocap::record {

namespace {

/// Reads and writes are in chunks: a take of hours is gigabytes.
constexpr std::size_t kChunk = 1 << 20;

class OpenFile {
 public:
  explicit OpenFile(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd_ < 0) fail("cannot open");
  }
  ~OpenFile() { ::close(fd_); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;

  [[nodiscard]] std::uint64_t size() const {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail("cannot stat");
    if (!S_ISREG(st.st_mode)) throw RepairError(path_.string() + ": not a regular file");
    return static_cast<std::uint64_t>(st.st_size);
  }
  /// Up to `n` bytes at `offset` (fewer only at the end of the file).
  [[nodiscard]] std::string read(std::uint64_t offset, std::size_t n) const {
    std::string out(n, '\0');
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out.data() + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) fail("read failed");
      if (r == 0) break;
      done += static_cast<std::size_t>(r);
    }
    out.resize(done);
    return out;
  }
  void write(std::uint64_t offset, std::string_view text) const {
    if (::pwrite(fd_, text.data(), text.size(), static_cast<off_t>(offset)) !=
        static_cast<ssize_t>(text.size()))
      fail("write failed");
  }
  void truncate(std::uint64_t size) const {
    if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) fail("truncate failed");
  }
  void sync() const {
    if (::fsync(fd_) != 0) fail("fsync failed");
  }
  [[noreturn]] void fail(const char* what) const {
    throw RecordError(path_.string() + ": " + what + ": " + std::strerror(errno));
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// The offset just after the last newline, or 0 if there is none.
std::uint64_t end_of_last_line(const OpenFile& file, std::uint64_t size) {
  std::uint64_t end = size;
  while (end > 0) {
    const std::uint64_t start = end > kChunk ? end - kChunk : 0;
    const std::string chunk = file.read(start, static_cast<std::size_t>(end - start));
    if (const auto at = chunk.rfind('\n'); at != std::string::npos) return start + at + 1;
    end = start;
  }
  return 0;
}

/// Newlines in [from, to).
std::uint64_t lines_between(const OpenFile& file, std::uint64_t from, std::uint64_t to) {
  std::uint64_t lines = 0;
  for (std::uint64_t at = from; at < to; at += kChunk) {
    const std::string chunk =
        file.read(at, static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, to - at)));
    lines += static_cast<std::uint64_t>(std::count(chunk.begin(), chunk.end(), '\n'));
  }
  return lines;
}

/// Sets `Frames:` of the BVH (already cut to whole lines, `size` bytes) to the frame lines it holds.
void repair_bvh(const OpenFile& file, const std::filesystem::path& path, std::uint64_t size, Repaired& out) {
  const std::string head = file.read(0, static_cast<std::size_t>(std::min<std::uint64_t>(size, kChunk)));
  const auto refuse = [&](const std::string& why) { throw RepairError(path.string() + ": " + why); };
  constexpr std::string_view kFrames = "\nMOTION\nFrames: ";
  const auto frames_at = head.find(kFrames);
  if (frames_at == std::string::npos) refuse("a BVH without 'MOTION' and 'Frames:' in its first megabyte");
  const std::size_t field = frames_at + kFrames.size();
  const auto field_end = head.find('\n', field);
  if (field_end == std::string::npos || field_end - field != static_cast<std::size_t>(kFrameCountWidth) ||
      head.compare(field_end, 13, "\nFrame Time: ") != 0) {
    refuse("its 'Frames:' line is not the one mocap-record writes (" + std::to_string(kFrameCountWidth) +
           " characters, then 'Frame Time:')");
  }
  const auto data = head.find('\n', field_end + 1);
  if (data == std::string::npos) refuse("no line after 'Frame Time:'");
  const std::uint64_t frames = lines_between(file, data + 1, size);
  std::string count = std::to_string(frames);
  count.resize(kFrameCountWidth, ' ');
  out.frames = frames;
  if (head.compare(field, count.size(), count) == 0) return;
  file.write(field, count);
  out.frames_rewritten = true;
}

}  // namespace

Repaired repair_recording(const std::filesystem::path& path) {
  const OpenFile file(path);
  const std::uint64_t size = file.size();
  const std::uint64_t keep = end_of_last_line(file, size);
  if (keep == 0) throw RepairError(path.string() + ": no complete line: nothing that can be kept");
  Repaired out;
  out.cut_bytes = size - keep;
  if (out.cut_bytes > 0) file.truncate(keep);
  if (file.read(0, 9) == "HIERARCHY") repair_bvh(file, path, keep, out);
  file.sync();
  return out;
}

}  // namespace mocap::record
