// SPDX-License-Identifier: MIT
#include "service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <algorithm>
#include <cstdint>

namespace mocap::server {

ServiceNotify::ServiceNotify() {
  std::uint64_t watchdog_us = 0;
  if (sd_watchdog_enabled(0, &watchdog_us) > 0 && watchdog_us > 0) {
    keep_alive_period_ = std::chrono::microseconds(watchdog_us / 2);
    next_keep_alive_ = Clock::now() + *keep_alive_period_;
  }
}

void ServiceNotify::ready(const std::string& status) const {
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}

void ServiceNotify::stopping() const { sd_notify(0, "STOPPING=1\nSTATUS=draining"); }

int ServiceNotify::wait_ms() const {
  if (!keep_alive_period_) return -1;
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(next_keep_alive_ - Clock::now());
  return static_cast<int>(std::max<std::chrono::milliseconds::rep>(0, left.count()));
}

void ServiceNotify::keep_alive() {
  if (!keep_alive_period_) return;
  const auto now = Clock::now();
  if (now < next_keep_alive_) return;
  sd_notify(0, "WATCHDOG=1");
  // From now, not from the missed deadline: a late wake-up must not be followed by a burst.
  next_keep_alive_ = now + *keep_alive_period_;
}

}  // namespace mocap::server
