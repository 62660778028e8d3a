// SPDX-License-Identifier: MIT
// Samples that reach no filter: those of sensor ids no actor has, and those whose id is not a valid name
// (names.hpp). Counted in bounded memory whatever arrives, logged within a budget a minute however long a
// flood lasts, and shared by Fast DDS's receive threads (the reader's content filter) and the ingest
// thread, hence the lock.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace mocap::server {

class UnknownSensors {
 public:
  /// At most `capacity` unknown ids are remembered; the oldest is forgotten to make room for a new one.
  explicit UnknownSensors(std::size_t capacity = 64) : capacity_(capacity) {}

  /// Counts one sample of the unknown sensor `id` (a valid name).
  void record(std::string_view id);
  /// Counts one sample whose id is not a valid name; `id` is shown escaped, `problem` says why.
  void record_invalid(std::string_view id, const std::string& problem);
  /// Counts the `samples` of an ImuBatch refused whole for `problem`; `name` (shown escaped) is the hub or
  /// sensor id that is not a valid name, if that is the problem.
  void record_invalid_batch(std::string_view name, const std::string& problem, std::uint64_t samples);

  struct Counts {
    std::uint64_t samples = 0;    ///< of unknown (valid) ids
    std::uint64_t forgotten = 0;  ///< ids dropped from the table to make room
    std::uint64_t invalid = 0;    ///< samples with an invalid id
    std::string last;             ///< the last unknown id, escaped
  };
  [[nodiscard]] Counts counts() const;
  /// What to log since the last call: ids first seen (escaped) and the first invalid id with its problem,
  /// at most `capacity` ids and one invalid id per kLogWindow (from the first line of the window, by `now`),
  /// and at the end of a window that left some out one line saying how many.
  [[nodiscard]] std::vector<std::string> take_news(std::chrono::steady_clock::time_point now);

  static constexpr std::chrono::seconds kLogWindow{60};

 private:
  /// Counts `samples` invalid ones; `what` is logged if this window has not logged an invalid one yet.
  void count_invalid(std::uint64_t samples, const std::string& what);

  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::set<std::string, std::less<>> ids_;
  std::deque<std::string> order_;  ///< ids_ by first sight, oldest first
  Counts counts_;
  std::vector<std::string> news_;
  // The log budget of the current window, which starts at the take_news() that returns its first line.
  std::optional<std::chrono::steady_clock::time_point> window_start_;
  std::size_t ids_logged_ = 0;
  bool invalid_logged_ = false;
  std::uint64_t ids_not_logged_ = 0;
  std::uint64_t invalid_not_logged_ = 0;
};

}  // namespace mocap::server
