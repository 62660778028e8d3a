// SPDX-License-Identifier: MIT
#include "mocap/dds/crashed_shm_ports.hpp"

#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <charconv>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

namespace mocap::dds {

namespace {

// The RTPS well-known ports (RTPS 2.2 §9.6.1.1 with Fast DDS's defaults): participant `id` of `domain`
// listens on kPortBase + kDomainGain × domain + kUnicastOffset + 2 × id (and one more); Fast DDS names
// each SHM port's lock file fastrtps_port<PORT>_el and holds it with flock while the port is open.
constexpr int kPortBase = 7400;
constexpr int kDomainGain = 250;
constexpr int kUnicastOffset = 10;

/// The port of a port's file: its segment "fastrtps_port<PORT>" or its lock file "fastrtps_port<PORT>_el".
std::optional<int> port_of(std::string_view name) {
  constexpr std::string_view kPrefix = "fastrtps_port";
  constexpr std::string_view kLockSuffix = "_el";
  if (!name.starts_with(kPrefix)) return std::nullopt;
  std::string_view digits = name.substr(kPrefix.size());
  if (digits.ends_with(kLockSuffix)) digits.remove_suffix(kLockSuffix.size());
  int port = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), port);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return port;
}

}  // namespace

CrashedShmPorts::CrashedShmPorts(int domain, const std::filesystem::path& shm_directory) {
  const int first = kPortBase + kDomainGain * domain + kUnicastOffset;
  const int end = kPortBase + kDomainGain * (domain + 1);
  std::set<int> ports;
  std::error_code error;  // no /dev/shm (or no access): nothing to hold
  for (const auto& entry : std::filesystem::directory_iterator(shm_directory, error)) {
    const auto port = port_of(entry.path().filename().string());
    if (port && *port >= first && *port < end) ports.insert(*port);
  }
  for (const int port : ports) {
    // A segment may have lost its lock file (removed by hand, or by a clean-up while a process still
    // mapped the segment): Fast DDS would take such a port as free too, so a lock file is made for the
    // time of the hold and removed with it.
    const auto lock = shm_directory / ("fastrtps_port" + std::to_string(port) + "_el");
    bool made = false;
    int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {
      fd = ::open(lock.c_str(), O_RDONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      made = fd >= 0;
    }
    if (fd < 0) continue;
    // Free: its process is gone. Held: a live participant's, which Fast DDS skips anyway.
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      held_.push_back({lock, fd, made});
    } else {
      ::close(fd);
    }
  }
}

CrashedShmPorts::~CrashedShmPorts() {
  for (const auto& port : held_) {
    // Unlinked while still locked: it never removes a lock file that another process has just taken.
    if (port.made) ::unlink(port.lock_file.c_str());
    ::close(port.fd);  // releases the lock
  }
}

std::vector<std::filesystem::path> CrashedShmPorts::held() const {
  std::vector<std::filesystem::path> files;
  for (const auto& port : held_) files.push_back(port.lock_file);
  return files;
}

}  // namespace mocap::dds
