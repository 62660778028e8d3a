// SPDX-License-Identifier: MIT
#include "mocap/server/filter_bank.hpp"

#include <cmath>

#include "mocap/filters/quaternion.hpp"

namespace mocap::server {

FilterBank::FilterBank(const ServerConfig& config)
    : stale_after_ns_(static_cast<std::int64_t>(std::llround(config.stale_after_s * 1e9))) {
  std::map<std::string, std::size_t, std::less<>> by_name;
  segments_.reserve(config.skeleton.segments.size());
  for (const auto& seg : config.skeleton.segments) {
    std::optional<std::size_t> parent;
    // load_config orders parents first, so a parent is always already here.
    if (auto it = by_name.find(seg.parent); it != by_name.end()) parent = it->second;
    by_name.emplace(seg.name, segments_.size());
    by_sensor_.emplace(seg.sensor, segments_.size());
    segments_.push_back({&seg, parent, IngestCheck(config.ingest), filters::make_filter(seg.filter), 0, 0});
  }
}

PushResult FilterBank::push(std::string_view sensor_id, std::uint32_t seq, filters::ImuSample sample,
                            std::int64_t now_ns) {
  PushResult result;
  const auto it = by_sensor_.find(sensor_id);
  if (it == by_sensor_.end()) {
    ++unknown_samples_;
    last_unknown_ = std::string(sensor_id);
    result.first_unknown = unknown_[last_unknown_]++ == 0;
    return result;
  }
  Slot& slot = segments_[it->second];
  result.segment = it->second;
  result.verdict = slot.check.check(seq, sample);
  if (!accepted(result.verdict)) return result;
  if (result.verdict == Verdict::kAcceptedAfterGap) slot.filter->reset();
  slot.filter->update(sample);
  slot.last_stamp_ns = sample.stamp_ns;
  slot.last_receive_ns = now_ns;
  return result;
}

filters::Quat FilterBank::orientation(std::size_t index) const {
  return segments_[index].filter->orientation();
}

SegmentEstimate FilterBank::estimate(std::size_t index, std::int64_t now_ns) const {
  const Slot& slot = segments_[index];
  SegmentEstimate e;
  e.segment = slot.config;
  e.stamp_ns = slot.last_stamp_ns;
  e.q_SegtoE = orientation(index);
  e.euler = filters::to_euler(e.q_SegtoE);
  e.q_joint =
      slot.parent ? filters::quat_mul(filters::quat_conj(orientation(*slot.parent)), e.q_SegtoE) : e.q_SegtoE;
  if (!slot.filter->initialised()) {
    e.health = Health::kInitialising;
  } else {
    e.health = now_ns - slot.last_receive_ns > stale_after_ns_ ? Health::kStale : Health::kOk;
  }
  e.accepted = slot.check.counters().accepted;
  e.rejected = slot.check.counters().rejected();
  return e;
}

}  // namespace mocap::server
