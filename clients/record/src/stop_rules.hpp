// SPDX-License-Identifier: MIT
// When a recording ends besides a signal (--count, --idle, --timeout), and the --ready-file for scripts:
// the same rules in every mode of mocap-record.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace mocap::record {

struct StopRules {
  std::uint64_t count = 0;  ///< stop after this many rows (segment) or frames (take); 0 = no limit
  double idle_s = 0.0;      ///< stop once nothing new arrived for this long, counted from the first
  double timeout_s = 0.0;   ///< give up after this long in all (exit 4); 0 = never
  std::string ready_file;   ///< created once the writers are matched
};

/// What a recording's loop asks each turn.
class StopWatch {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Expired { kNo, kIdle, kTimeout };

  explicit StopWatch(const StopRules& rules) : rules_(rules), start_(Clock::now()) {}

  /// Something new arrived now.
  void received() { last_ = Clock::now(); }
  [[nodiscard]] Expired expired() const;
  /// Writes the ready file the first time `matched` holds (nothing when none was asked for).
  void ready(bool matched);
  [[nodiscard]] bool waiting_for_ready() const { return !ready_ && !rules_.ready_file.empty(); }

 private:
  const StopRules& rules_;
  Clock::time_point start_;
  std::optional<Clock::time_point> last_;
  bool ready_ = false;
};

}  // namespace mocap::record
