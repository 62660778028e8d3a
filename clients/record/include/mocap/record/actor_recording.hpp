// SPDX-License-Identifier: MIT
// One actor's part of a take: its skeleton frames to CSV (as they come) and BVH (resampled to a fixed
// rate), with every frame the daemon numbered but that never arrived counted.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "SegmentState.h"  // SkeletonFrame
#include "mocap/record/bvh.hpp"
#include "mocap/record/pose.hpp"
#include "mocap/record/record_file.hpp"
#include "mocap/record/take_paths.hpp"
#include "mocap/server/config.hpp"

namespace mocap::record {

/// What a take of one actor holds, for the summary line and the exit code.
struct ActorSummary {
  std::string actor;
  std::uint64_t frames = 0;        ///< skeleton frames written to the CSV
  std::uint64_t lost = 0;          ///< frames the daemon numbered that never arrived
  std::uint64_t renumbered = 0;    ///< times the frame counter went back (the daemon restarted)
  std::uint64_t mismatched = 0;    ///< frames whose segments are not the configuration's (not written)
  std::uint64_t out_of_order = 0;  ///< frames older than the one before (in the CSV, not in the BVH)
  std::uint64_t bvh_frames = 0;
  std::optional<std::int64_t> first_stamp_ns;
  std::optional<std::int64_t> last_stamp_ns;
  [[nodiscard]] bool complete() const { return lost == 0 && mismatched == 0; }
};

class ActorRecording {
 public:
  /// Creates the files at once (RecordError if it cannot); `layout` null: no BVH.
  ActorRecording(const server::SkeletonConfig& skeleton, const BvhLayout* layout, const TakeFiles& files,
                 double fps);

  /// One skeleton frame of this actor. Throws RecordError when a file cannot be written.
  void add(const mocap::SkeletonFrame& frame);
  /// Writes everything pending (rows, BVH frames, the BVH's frame count).
  void flush();
  /// Flushes, syncs and closes the files; the summary of the take.
  ActorSummary close();

  [[nodiscard]] const ActorSummary& summary() const { return summary_; }
  [[nodiscard]] const TakeFiles& files() const { return files_; }

 private:
  [[nodiscard]] bool matches(const mocap::SkeletonFrame& frame) const;
  void count_frame_number(std::uint64_t frame);

  const server::SkeletonConfig& skeleton_;
  TakeFiles files_;
  RecordFile csv_;
  std::unique_ptr<BvhFile> bvh_;
  Resampler resampler_;
  std::vector<Pose> resampled_;
  std::optional<std::uint64_t> last_frame_;
  ActorSummary summary_;
};

}  // namespace mocap::record
