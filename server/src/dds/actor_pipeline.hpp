// SPDX-License-Identifier: MIT
// One actor's way from a sample to the wire: its segments' filters (the FilterBank) and the wire messages
// it publishes, kept from sample to sample with their names set so that the hot path copies no string.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "SegmentState.h"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"

namespace mocap::server {

/// Where the pipelines publish: the daemon's DataWriters, or a fake in a test. Segment states and batches
/// come from the workers, several actors' at once; skeleton frames from the ingest thread.
class SegmentWriters {
 public:
  virtual ~SegmentWriters() = default;
  virtual void write_segment(mocap::SegmentState& state) = 0;
  virtual void write_batch(mocap::SegmentBatch& batch) = 0;
  virtual void write_skeleton(mocap::SkeletonFrame& frame) = 0;
};

/// Runs on one thread at a time: the ingest thread without workers, else the actor's worker while it is
/// busy and the ingest thread while it is idle.
class ActorPipeline {
 public:
  /// Actor number `index` of `config`, which outlives it, as does `writers`.
  ActorPipeline(const ServerConfig& config, std::size_t index, SegmentWriters& writers);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] FilterBank& bank() { return bank_; }
  [[nodiscard]] const FilterBank& bank() const { return bank_; }

  /// Checks a sample, feeds its segment's filter and updates the segment's wire state: written at once
  /// with segment_per_sample, and in the next batch either way. A rejected sample is logged (once per
  /// segment at warn level).
  void filter(std::string_view sensor_id, std::uint32_t seq, const filters::ImuSample& sample);
  /// Writes the SegmentBatch of the segments that changed since the last one, if any did.
  void publish_segment_batch();
  /// Writes `frame` (the bank's last frame()) as the next SkeletonFrame if `force`, or if a segment's
  /// samples judged or health changed since the last one: an unchanged skeleton is not sent again, a late
  /// joiner gets the last one from TRANSIENT_LOCAL.
  void publish_skeleton(std::span<const SegmentEstimate> frame, bool force);

 private:
  const std::string& name_;  ///< its skeleton.name
  SegmentWriters& writers_;
  FilterBank bank_;
  bool segment_per_sample_;
  std::vector<bool> rejection_logged_;
  /// What the last SkeletonFrame said per segment: samples judged, health.
  std::vector<std::pair<std::uint64_t, Health>> last_skeleton_;
  std::vector<mocap::SegmentState> segment_wire_;
  mocap::SkeletonFrame skeleton_wire_;
  /// The segments whose estimate changed since the last batch, in the order they did.
  std::vector<std::size_t> changed_;
  std::vector<bool> in_changed_;
  mocap::SegmentBatch batch_wire_;
};

}  // namespace mocap::server
