// SPDX-License-Identifier: MIT
// The processes mocap-bench measures (mocapd, mocap-relay): started with posix_spawn, output to a log
// file, stopped by SIGTERM (SIGKILL after a grace period) in the destructor at the latest; their CPU time
// and resident size read from /proc.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace mocap::clients::loadbench {

class Spawned {
 public:
  /// Starts argv[0] (a path) with stdout and stderr appended to `log`. Throws std::runtime_error.
  Spawned(const std::vector<std::string>& argv, const std::string& log);
  ~Spawned();
  Spawned(const Spawned&) = delete;
  Spawned& operator=(const Spawned&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// True while the process has not exited.
  [[nodiscard]] bool running();
  /// SIGTERM, then waits up to `grace` (SIGKILL after it); the exit code, or -signal.
  int stop(std::chrono::milliseconds grace);

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// utime + stime of `pid` in seconds (/proc/PID/stat), or nullopt if it is gone.
[[nodiscard]] std::optional<double> cpu_seconds(pid_t pid);
/// VmRSS of `pid` in kB (/proc/PID/status), or nullopt.
[[nodiscard]] std::optional<long> rss_kb(pid_t pid);
/// The 1-minute load average (/proc/loadavg), or -1.
[[nodiscard]] double load_average();

}  // namespace mocap::clients::loadbench
