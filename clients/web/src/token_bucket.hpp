// SPDX-License-Identifier: MIT
// A rate limit: at most `burst` events at once and `per_second` on average over time (a token bucket, kept
// as the generic cell rate algorithm: one time point, integer arithmetic, so the count is exact). mocap-web
// limits each browser's messages with it, and its own log lines about refused connections.
#pragma once

#include <algorithm>
#include <chrono>

namespace mocap::web {

class TokenBucket {
 public:
  using Clock = std::chrono::steady_clock;

  TokenBucket(double per_second, int burst, Clock::time_point now = Clock::now())
      : interval_(
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / per_second))),
        tolerance_(interval_ * (burst - 1)),
        due_(now) {}

  /// True when one more event fits now (and counts it).
  bool take(Clock::time_point now = Clock::now()) {
    const auto due = std::max(due_, now);
    if (due - now > tolerance_) return false;
    due_ = due + interval_;
    return true;
  }

 private:
  Clock::duration interval_;   // between two events at the sustained rate
  Clock::duration tolerance_;  // how far ahead of the sustained rate a burst may run
  Clock::time_point due_;      // when the sustained rate would allow the next event
};

}  // namespace mocap::web
