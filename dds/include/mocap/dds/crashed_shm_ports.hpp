// SPDX-License-Identifier: MIT
#pragma once

#include <filesystem>
#include <vector>

namespace mocap::dds {

/// Fast DDS 2.9 gives a new participant on shared memory the lowest participant id whose port no live
/// process holds, and a participant killed with SIGKILL leaves its ports behind with nobody holding them.
/// A process started again (mocapd under systemd after a crash) then takes the dead one's ports, finds
/// them broken, deletes and recreates their segments: but the processes that kept running still map
/// the deleted segments and write into them, so nothing they send ever reaches the new process (Fast DDS
/// issue 5053, fixed upstream after 2.9 by eProsima/Fast-DDS#4728). While an instance of this class
/// lives, it holds the lock of every such port of `domain`, so that a participant created meanwhile
/// takes new ports, whose segments everyone opens afresh; the dead ports stay as they are until
/// `fastdds shm clean`.
class CrashedShmPorts {
 public:
  explicit CrashedShmPorts(int domain,
                           const std::filesystem::path& shm_directory = std::filesystem::path("/dev/shm"));
  ~CrashedShmPorts();
  CrashedShmPorts(const CrashedShmPorts&) = delete;
  CrashedShmPorts& operator=(const CrashedShmPorts&) = delete;

  /// The lock files of the ports held, in the order of their port numbers (for a segment that had lost
  /// its lock file, the one made for the hold).
  [[nodiscard]] std::vector<std::filesystem::path> held() const;

 private:
  struct HeldPort {
    std::filesystem::path lock_file;
    int fd;
    bool made;  ///< made for the hold, removed with it
  };
  std::vector<HeldPort> held_;
};

}  // namespace mocap::dds
