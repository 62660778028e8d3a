// SPDX-License-Identifier: MIT
#include "mocap/record/record_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace mocap::record {

RecordFile::RecordFile(std::filesystem::path path, Mode mode) : path_(std::move(path)) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (mode == Mode::kNew ? O_EXCL : O_TRUNC);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) fail("cannot create");
}

RecordFile::~RecordFile() {
  if (fd_ < 0) return;
  try {
    flush();
  } catch (const RecordError&) {
    // The owner that cares called close(); a destructor may not throw.
  }
  ::close(fd_);
}

void RecordFile::fail(const char* what) const {
  throw RecordError(path_.string() + ": " + what + ": " + std::strerror(errno));
}

void RecordFile::flush() {
  std::size_t done = 0;
  while (done < pending_.size()) {
    const ssize_t n = ::write(fd_, pending_.data() + done, pending_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // Keep what was not written, so that nothing is reported as on disk that is not.
      pending_.erase(0, done);
      written_ += done;
      fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  written_ += done;
  pending_.clear();
}

void RecordFile::overwrite(std::uint64_t offset, std::string_view text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n =
        ::pwrite(fd_, text.data() + done, text.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed");
    done += static_cast<std::size_t>(n);
  }
}

void RecordFile::close() {
  if (fd_ < 0) return;
  flush();
  if (::fsync(fd_) != 0) fail("fsync failed");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close failed");
}

}  // namespace mocap::record
