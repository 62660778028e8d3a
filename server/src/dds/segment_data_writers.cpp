// SPDX-License-Identifier: MIT
#include "segment_data_writers.hpp"

#include <algorithm>

#include "mocap/dds/write.hpp"

namespace mocap::server {

SegmentDataWriters::SegmentDataWriters(eprosima::fastdds::dds::DataWriter& segment,
                                       eprosima::fastdds::dds::DataWriter& batch,
                                       eprosima::fastdds::dds::DataWriter& skeleton,
                                       std::atomic<std::uint64_t>& failures)
    : segment_(segment), batch_(batch), skeleton_(skeleton), failures_(failures) {}

namespace {

std::uint32_t matched(eprosima::fastdds::dds::DataWriter& writer) {
  eprosima::fastdds::dds::PublicationMatchedStatus status;
  writer.get_publication_matched_status(status);
  return static_cast<std::uint32_t>(std::max(0, status.current_count));
}

}  // namespace

SegmentDataWriters::MatchedReaders SegmentDataWriters::matched_readers() const {
  return {matched(segment_), matched(batch_), matched(skeleton_)};
}

void SegmentDataWriters::wait_for_acknowledgments(std::chrono::steady_clock::time_point deadline) {
  for (auto* writer : {&segment_, &batch_, &skeleton_}) dds::acknowledged_by(*writer, deadline);
}

void SegmentDataWriters::write_segment(mocap::SegmentState& state) {
  const std::lock_guard lock(segment_mutex_);
  if (!segment_.write(&state)) ++failures_;
}

void SegmentDataWriters::write_batch(mocap::SegmentBatch& batch) {
  const std::lock_guard lock(batch_mutex_);
  if (!batch_.write(&batch)) ++failures_;
}

void SegmentDataWriters::write_skeleton(mocap::SkeletonFrame& frame) {
  if (!skeleton_.write(&frame)) ++failures_;
}

}  // namespace mocap::server
