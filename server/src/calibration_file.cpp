// SPDX-License-Identifier: MIT
#include "mocap/server/calibration_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "config/yaml_reader.hpp"
#include "mocap/filters/param_field.hpp"

namespace mocap::server {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// A double-quoted YAML scalar: quotes, backslashes and control characters escaped.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", u);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string file_text(const Calibration& calibration) {
  std::ostringstream out;
  out.precision(17);
  out << "# mocapd pose calibration (docs/skeleton.md), written by mocapd and read at its start.\n"
      << "# mountings: sensor id -> [w, x, y, z], the rotation sensor -> segment.\n"
      << "pose: " << quoted(calibration.pose) << "\n"
      << "heading_deg: " << calibration.heading_rad / kDeg << "\n"
      << "mountings:" << (calibration.mountings.empty() ? " {}" : "") << "\n";
  for (const auto& [sensor, q] : calibration.mountings) {
    out << "  " << quoted(sensor) << ": [" << q(0) << ", " << q(1) << ", " << q(2) << ", " << q(3) << "]\n";
  }
  return out.str();
}

Calibration read_calibration(YamlReader& reader) {
  Calibration c;
  if (reader.has_errors()) return c;  // the file could not be read at all
  if (!reader.root() || reader.root().IsNull()) {
    reader.error_at_line(1, "", "empty calibration file");
    return c;
  }
  const auto m = reader.map(reader.root(), "", {"pose", "heading_deg", "mountings"});
  if (!m) return c;
  m->require({"pose", "heading_deg", "mountings"});
  m->read("pose", c.pose);
  if (double deg = 0.0; m->read("heading_deg", deg, Range::closed(-360, 360))) c.heading_rad = deg * kDeg;
  if (const auto mountings = m->map("mountings")) {
    for (const auto& e : mountings->entries()) {
      const std::string key = mountings->path(e.key);
      const auto q = reader.vector4(e.value, key, Range::finite());
      if (!q) continue;
      if (std::abs(q->norm() - 1.0) > 1e-6) {
        reader.error(
            e.value, key,
            "expected a unit quaternion [w, x, y, z], its norm is " + filters::format_value(q->norm()));
        continue;
      }
      c.mountings[e.key] = *q;
    }
  }
  return c;
}

/// A file descriptor, closed once.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    std::swap(fd_, other.fd_);
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { close(); }
  [[nodiscard]] int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }
  /// close(2)'s result: a write may first fail here (NFS, quotas).
  int close() { return fd_ >= 0 ? ::close(std::exchange(fd_, -1)) : 0; }

 private:
  int fd_;
};

/// `what` and the current errno, as save_calibration's exception.
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error("cannot save calibration to " + path.string() + ": " + what + ": " +
                           std::generic_category().message(errno));
}

/// Replaces `path` by a file holding `text`, so that `path` always holds the old or the new file, whole
/// (a crash or a full disk never leaves half a file), and stays so after a power cut: a fresh temporary
/// file in the same directory, fsync, rename over `path`, fsync of the directory. The temporary file is
/// created with O_EXCL (which never opens what is already there, a symlink included) under a name no one
/// can plant in advance; rename replaces a symlink at `path` instead of writing through it.
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  if (!path.has_filename()) {
    errno = EISDIR;
    fail(path, "not a file name");
  }
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    errno = ec.value();
    fail(path, "cannot create " + dir.string());
  }
  const Fd dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!dir_fd) fail(path, "cannot open " + dir.string());
  const std::string name = path.filename().string();
  std::random_device random;
  std::string temp;
  Fd out;
  for (int attempt = 0; attempt < 8 && !out; ++attempt) {
    char suffix[48];
    std::snprintf(suffix, sizeof suffix, ".%ld.%08x%08x.tmp", static_cast<long>(::getpid()), random(),
                  random());
    temp = "." + name + suffix;
    out =
        Fd(::openat(dir_fd.get(), temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666));
    if (!out && errno != EEXIST) break;
  }
  if (!out) fail(path, "cannot create a temporary file in " + dir.string());
  // Removes the temporary file on every failure below.
  struct TempFile {
    int dir;
    const std::string& name;
    bool renamed = false;
    ~TempFile() {
      if (!renamed) ::unlinkat(dir, name.c_str(), 0);
    }
  } guard{dir_fd.get(), temp};
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(out.get(), text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(path, "cannot write " + (dir / temp).string());
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(out.get()) != 0) fail(path, "cannot sync " + (dir / temp).string());
  if (out.close() != 0) fail(path, "cannot write " + (dir / temp).string());
  if (::renameat(dir_fd.get(), temp.c_str(), dir_fd.get(), name.c_str()) != 0) {
    fail(path, "cannot rename " + (dir / temp).string() + " over it");
  }
  guard.renamed = true;
  if (::fsync(dir_fd.get()) != 0) fail(path, "cannot sync " + dir.string());
}

}  // namespace

void save_calibration(const std::filesystem::path& path, const Calibration& calibration) {
  write_atomically(path, file_text(calibration));
}

std::optional<Calibration> load_calibration(const std::filesystem::path& path) {
  return read_document(
      path.string(), [&] { return YamlReader::from_file_if_exists(path); }, read_calibration);
}

Calibration load_calibration_text(const std::string& text, const std::string& source) {
  return *read_document(
      source, [&] { return YamlReader(text, source); }, read_calibration);
}

}  // namespace mocap::server
