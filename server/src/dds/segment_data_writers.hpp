// SPDX-License-Identifier: MIT
// The actor pipelines' writers over DDS: mocap/segment, mocap/segments and mocap/skeleton.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <mutex>

#include "actor_pipeline.hpp"

namespace mocap::server {

/// DataWriter::write() is thread-safe but for the key: Fast DDS 2.9 computes it before it takes the
/// writer's lock, with the generated getKey(), which serialises into one buffer and one MD5 state per type,
/// so two workers writing one keyed type at once corrupt each other's instance handle (ThreadSanitizer
/// found it, docs/daemon.md "Threads"). So the writes of segments and batches, which the workers share,
/// take a mutex per writer: uncontended without workers; with them, what it serialises is mostly
/// serialised inside write() already, under the writer's own lock.
class SegmentDataWriters final : public SegmentWriters {
 public:
  /// The writers outlive this; a failed write counts in `failures`.
  SegmentDataWriters(eprosima::fastdds::dds::DataWriter& segment, eprosima::fastdds::dds::DataWriter& batch,
                     eprosima::fastdds::dds::DataWriter& skeleton, std::atomic<std::uint64_t>& failures);

  struct MatchedReaders {
    std::uint32_t segment = 0;
    std::uint32_t batch = 0;
    std::uint32_t skeleton = 0;
  };
  [[nodiscard]] MatchedReaders matched_readers() const;
  /// Waits until `deadline` at most for the writers' readers to acknowledge what they wrote.
  void wait_for_acknowledgments(std::chrono::steady_clock::time_point deadline);

  void write_segment(mocap::SegmentState& state) override;
  void write_batch(mocap::SegmentBatch& batch) override;
  void write_skeleton(mocap::SkeletonFrame& frame) override;

 private:
  eprosima::fastdds::dds::DataWriter& segment_;
  eprosima::fastdds::dds::DataWriter& batch_;
  eprosima::fastdds::dds::DataWriter& skeleton_;
  std::atomic<std::uint64_t>& failures_;
  std::mutex segment_mutex_;
  std::mutex batch_mutex_;
};

}  // namespace mocap::server
