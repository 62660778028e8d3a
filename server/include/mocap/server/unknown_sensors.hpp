// SPDX-License-Identifier: MIT
// Samples that reach no filter: those of sensor ids no actor has, and those whose id is not a valid name
// (names.hpp). Counted in bounded memory whatever arrives, and shared by Fast DDS's receive threads (the
// reader's content filter) and the ingest thread, hence the lock.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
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

  struct Counts {
    std::uint64_t samples = 0;    ///< of unknown (valid) ids
    std::uint64_t forgotten = 0;  ///< ids dropped from the table to make room
    std::uint64_t invalid = 0;    ///< samples with an invalid id
    std::string last;             ///< the last unknown id, escaped
  };
  [[nodiscard]] Counts counts() const;
  /// What to log since the last call, each once: ids first seen (escaped), and the first invalid id of
  /// the period with its problem.
  [[nodiscard]] std::vector<std::string> take_news();

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::set<std::string, std::less<>> ids_;
  std::deque<std::string> order_;  ///< ids_ by first sight, oldest first
  Counts counts_;
  std::vector<std::string> news_;
  bool invalid_reported_ = false;  ///< since the last take_news()
};

}  // namespace mocap::server
