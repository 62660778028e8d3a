// SPDX-License-Identifier: MIT
// When the ingest thread publishes the next SkeletonFrame and ServerStatus.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace mocap::server {

/// A frame is due a frame period after the last one, a status a status period after the last one or at
/// once when something it reports changed; each next one counts from when the last was due and seen.
class PublishCadence {
 public:
  using Clock = std::chrono::steady_clock;

  PublishCadence(double frame_rate_hz, double status_period_s, Clock::time_point start)
      : frame_period_(std::llround(1e9 / frame_rate_hz)),
        status_period_(std::llround(status_period_s * 1e9)),
        next_frame_(start + frame_period_),
        next_status_(start + status_period_),
        last_status_(start) {}

  /// The next instant something is due: the ingest thread waits no longer.
  [[nodiscard]] Clock::time_point next() const { return std::min(next_frame_, next_status_); }
  /// Whether a frame is due at `now`; if so, the next one is a period after `now`.
  bool frame_due(Clock::time_point now) {
    if (now < next_frame_) return false;
    next_frame_ = now + frame_period_;
    return true;
  }
  /// If a status is due at `now` (or `changed`): the seconds since the last one, the next one a period
  /// after `now`.
  std::optional<double> status_due(Clock::time_point now, bool changed) {
    if (now < next_status_ && !changed) return std::nullopt;
    const double since = since_status(now);
    last_status_ = now;
    next_status_ = now + status_period_;
    return since;
  }
  /// Seconds from the last status to `now`.
  [[nodiscard]] double since_status(Clock::time_point now) const {
    return std::chrono::duration<double>(now - last_status_).count();
  }

 private:
  std::chrono::nanoseconds frame_period_;
  std::chrono::nanoseconds status_period_;
  Clock::time_point next_frame_;
  Clock::time_point next_status_;
  Clock::time_point last_status_;
};

}  // namespace mocap::server
