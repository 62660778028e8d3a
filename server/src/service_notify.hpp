// SPDX-License-Identifier: MIT
// mocapd's side of systemd's notify protocol (Type=notify, WatchdogSec=): READY=1 once the daemon serves,
// WATCHDOG=1 keep-alives at half the watchdog interval, STOPPING=1 when a stop begins. Started without
// NOTIFY_SOCKET (by hand, in a container, by a test) every call does nothing, so mocapd needs no flag.
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace mocap::server {

class ServiceNotify {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC (and WATCHDOG_PID, which must be this process) once.
  ServiceNotify();

  /// READY=1 with a STATUS= line for `systemctl status`: call once the readers and writers exist.
  void ready(const std::string& status) const;
  /// STOPPING=1: the stop began (drain, final status, acknowledgements still to come).
  void stopping() const;

  /// How long the main loop may sleep before keep_alive() is due, for poll(): -1 (forever) without a
  /// watchdog.
  [[nodiscard]] int wait_ms() const;
  /// WATCHDOG=1 if half the watchdog interval has passed since the last one; call after every wake-up.
  void keep_alive();

 private:
  using Clock = std::chrono::steady_clock;
  /// Half of WATCHDOG_USEC, the keep-alive period systemd's documentation recommends; none without it.
  std::optional<Clock::duration> keep_alive_period_;
  Clock::time_point next_keep_alive_;
};

}  // namespace mocap::server
