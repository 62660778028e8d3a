// SPDX-License-Identifier: MIT
#include "latency_probe.hpp"

#include "SegmentStatePubSubTypes.h"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"

namespace mocap::clients {

LatencyProbe::LatencyProbe(dds::Participant& participant, const dds::QosSpec& segment_qos)
    : reader_(participant.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic, segment_qos)),
      thread_([this] { receive_loop(); }) {}

LatencyProbe::~LatencyProbe() {
  stop_.set_trigger_value(true);
  thread_.join();
}

bool LatencyProbe::wait_matched(std::chrono::milliseconds timeout) {
  return dds::wait_for_writers(*reader_, 1, timeout);
}

void LatencyProbe::sending(const std::string& sensor_id, std::int64_t stamp_ns) {
  const std::lock_guard lock(mutex_);
  pending_[{sensor_id, stamp_ns}] = Clock::now();
  ++sent_;
}

void LatencyProbe::receive_loop() {
  dds::take_loop<mocap::SegmentState>(
      *reader_, &stop_, [this] { return stop_.get_trigger_value(); },
      [this](const mocap::SegmentState& s, const auto& /*info*/) {
        const auto now = Clock::now();
        const std::lock_guard lock(mutex_);
        const auto it = pending_.find({s.sensor_id().to_string(), s.stamp_ns()});
        if (it == pending_.end()) return;
        histogram_.add(std::chrono::duration<double, std::micro>(now - it->second).count());
        pending_.erase(it);
      });
}

LatencyStats LatencyProbe::summary(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    {
      const std::lock_guard lock(mutex_);
      if (histogram_.count() == sent_) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::lock_guard lock(mutex_);
  return histogram_.stats(sent_);
}

}  // namespace mocap::clients
