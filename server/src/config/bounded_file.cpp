// SPDX-License-Identifier: MIT
#include "config/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace mocap::server {

FileBytes read_bounded_file(const std::filesystem::path& path) {
  const auto why = [](const char* what) {
    return std::string(what) + ": " + std::generic_category().message(errno);
  };
  FileBytes out;
  // O_NONBLOCK: open() of a FIFO must not wait for a writer; reads block again below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    out.missing = errno == ENOENT || errno == ENOTDIR;
    out.error = why("cannot open file");
    return out;
  }
  struct stat st {};
  const int flags = ::fcntl(fd, F_GETFL);
  if (::fstat(fd, &st) != 0 || flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    out.error = why("cannot read file");
  } else if (S_ISDIR(st.st_mode)) {
    out.error = "is a directory, not a file";
  } else {
    // Read one byte beyond the limit: st_size lies for /proc files and pipes, and a file may grow.
    std::string buffer(kYamlMaxBytes + 1, '\0');
    std::size_t size = 0;
    while (size < buffer.size()) {
      const ssize_t n = ::read(fd, buffer.data() + size, buffer.size() - size);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        out.error = why("cannot read file");
        break;
      }
      if (n == 0) break;
      size += static_cast<std::size_t>(n);
    }
    buffer.resize(size);
    out.text = std::move(buffer);
  }
  ::close(fd);
  return out;
}

}  // namespace mocap::server
