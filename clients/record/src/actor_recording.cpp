// SPDX-License-Identifier: MIT
#include "mocap/record/actor_recording.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "mocap/record/skeleton_csv.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::record {

ActorRecording::ActorRecording(const server::SkeletonConfig& skeleton, const BvhLayout* layout,
                               const TakeFiles& files, double fps)
    : skeleton_(skeleton), files_(files), csv_(files.csv, RecordFile::Mode::kReplace), resampler_(fps) {
  summary_.actor = skeleton.name;
  csv_.append(skeleton_csv_header(skeleton));
  csv_.flush();
  if (layout != nullptr) bvh_ = std::make_unique<BvhFile>(files.bvh, *layout, fps, RecordFile::Mode::kNew);
}

bool ActorRecording::matches(const mocap::SkeletonFrame& frame) const {
  const auto& segments = frame.segments();
  if (segments.size() != skeleton_.segments.size()) return false;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (server::view(segments[i].segment()) != skeleton_.segments[i].name) return false;
  }
  return true;
}

void ActorRecording::count_frame_number(std::uint64_t frame) {
  if (last_frame_ && frame > *last_frame_ + 1) {
    const std::uint64_t missed = frame - *last_frame_ - 1;
    summary_.lost += missed;
    spdlog::warn("actor '{}': {} skeleton frame(s) lost ({}..{}), {} in this take", summary_.actor, missed,
                 *last_frame_ + 1, frame - 1, summary_.lost);
  } else if (last_frame_ && frame <= *last_frame_) {
    ++summary_.renumbered;
    spdlog::warn("actor '{}': frame number went back from {} to {} (the daemon restarted?)", summary_.actor,
                 *last_frame_, frame);
  }
  last_frame_ = frame;
}

void ActorRecording::add(const mocap::SkeletonFrame& frame) {
  count_frame_number(frame.frame());
  if (!matches(frame)) {
    if (summary_.mismatched++ == 0) {
      spdlog::error(
          "actor '{}': frame {} has {} segments that are not those of the configuration ({}): not "
          "recorded; does the daemon run another configuration?",
          summary_.actor, frame.frame(), frame.segments().size(), skeleton_.segments.size());
    }
    return;
  }
  csv_.append(skeleton_csv_row(frame));
  ++summary_.frames;
  if (!summary_.first_stamp_ns) summary_.first_stamp_ns = frame.stamp_ns();
  summary_.last_stamp_ns = frame.stamp_ns();
  const auto& segments = frame.segments();
  // A frame before any sensor's first sample (the daemon's initial state) holds no motion and an instant
  // on no sensor's clock: the BVH starts at the first measured frame.
  const bool measured = std::any_of(segments.begin(), segments.end(), [](const mocap::SegmentState& s) {
    return s.health() != mocap::SEGMENT_INITIALISING;
  });
  if (!bvh_ || (!measured && !resampler_.started())) return;
  Pose pose;
  pose.root_position = server::from_wire(segments[0].position());
  pose.joints.reserve(segments.size());
  for (const auto& s : segments) pose.joints.push_back(server::from_wire(s.joint()));
  resampled_.clear();
  if (!resampler_.push(frame.stamp_ns(), pose, resampled_)) {
    if (summary_.out_of_order++ == 0) {
      spdlog::warn("actor '{}': frame {} is older than the one before: kept in the CSV, left out of the BVH",
                   summary_.actor, frame.frame());
    }
  }
  for (const auto& p : resampled_) bvh_->add(p);
  summary_.bvh_frames = bvh_->frames();
}

void ActorRecording::flush() {
  csv_.flush();
  if (bvh_) bvh_->flush();
}

ActorSummary ActorRecording::close() {
  csv_.close();
  if (bvh_) bvh_->close();
  return summary_;
}

}  // namespace mocap::record
