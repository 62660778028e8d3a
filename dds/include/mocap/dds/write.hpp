// SPDX-License-Identifier: MIT
// The one bounded write of mocap's publishers. A reliable keep_all writer's write() blocks up to
// max_blocking_ms on a full window and then returns false: the readers are slow. The budget is per sample,
// so a long run survives any number of such stalls as long as each one clears. And the bounded wait at
// the end for what was written to be acknowledged.
#pragma once

#include <algorithm>
#include <chrono>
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

/// Waits until `writer`'s reliable readers have acknowledged what it wrote, or until `deadline`; false at
/// the deadline. Writers given one deadline wait until it together, not each in turn: a reader that never
/// answers (a client that just exited, whose lease has not run out) costs a stop the wait once.
inline bool acknowledged_by(eprosima::fastdds::dds::DataWriter& writer,
                            std::chrono::steady_clock::time_point deadline) {
  const auto left =
      std::max(deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration{});
  return writer.wait_for_acknowledgments(
             eprosima::fastrtps::Duration_t(std::chrono::duration<double>(left).count())) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

}  // namespace mocap::dds
