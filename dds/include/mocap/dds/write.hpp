// SPDX-License-Identifier: MIT
// The one bounded write of mocap's publishers. A reliable keep_all writer's write() blocks up to
// max_blocking_ms on a full window and then returns false: the readers are slow. The budget is per sample,
// so a long run survives any number of such stalls as long as each one clears.
#pragma once

#include <fastdds/dds/publisher/DataWriter.hpp>

namespace mocap::dds {

/// Attempts at one sample before write_with_retry gives up (each may block up to max_blocking_ms).
inline constexpr int kWriteAttempts = 100;

enum class WriteResult { kWritten, kGaveUp, kStopped };

/// Writes `sample`, trying again while write() fails, at most kWriteAttempts times; `stop()` (checked
/// between attempts) abandons it early.
template <class T, class Stop>
WriteResult write_with_retry(eprosima::fastdds::dds::DataWriter& writer, T& sample, Stop&& stop) {
  for (int attempt = 0; attempt < kWriteAttempts; ++attempt) {
    if (writer.write(&sample)) return WriteResult::kWritten;
    if (stop()) return WriteResult::kStopped;
  }
  return WriteResult::kGaveUp;
}

}  // namespace mocap::dds
