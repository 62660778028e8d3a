// SPDX-License-Identifier: MIT
#include "mocap/dds/crashed_shm_ports.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <optional>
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

/// The port of a lock file's name, if it is one: "fastrtps_port<PORT>_el".
std::optional<int> port_of_lock_file(std::string_view name) {
  constexpr std::string_view kPrefix = "fastrtps_port";
  constexpr std::string_view kSuffix = "_el";
  if (!name.starts_with(kPrefix) || !name.ends_with(kSuffix)) return std::nullopt;
  const std::string_view digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  int port = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), port);
  if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return port;
}

}  // namespace

CrashedShmPorts::CrashedShmPorts(int domain, const std::filesystem::path& shm_directory) {
  const int first = kPortBase + kDomainGain * domain + kUnicastOffset;
  const int end = kPortBase + kDomainGain * (domain + 1);
  std::vector<std::pair<int, std::filesystem::path>> candidates;
  std::error_code error;  // no /dev/shm (or no access): nothing to hold
  for (const auto& entry : std::filesystem::directory_iterator(shm_directory, error)) {
    const auto port = port_of_lock_file(entry.path().filename().string());
    if (port && *port >= first && *port < end) candidates.emplace_back(*port, entry.path());
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [port, path] : candidates) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    // Free: its process is gone. Held: a live participant's, which Fast DDS skips anyway.
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      descriptors_.push_back(fd);
      held_.push_back(path);
    } else {
      ::close(fd);
    }
  }
}

CrashedShmPorts::~CrashedShmPorts() {
  for (const int fd : descriptors_) ::close(fd);  // closing releases the lock
}

}  // namespace mocap::dds
