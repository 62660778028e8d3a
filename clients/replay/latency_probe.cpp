// SPDX-License-Identifier: MIT
#include "latency_probe.hpp"

#include <algorithm>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "SegmentStatePubSubTypes.h"
#include "mocap/dds/topics.hpp"

namespace mocap::clients {

namespace fdds = eprosima::fastdds::dds;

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
  fdds::WaitSet waitset;
  reader_->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader_->get_statuscondition());
  waitset.attach_condition(stop_);
  while (!stop_.get_trigger_value()) {
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    fdds::LoanableSequence<mocap::SegmentState> samples;
    fdds::SampleInfoSeq infos;
    while (reader_->take(samples, infos, 256) == ReturnCode_t::RETCODE_OK) {
      const auto now = Clock::now();
      const std::lock_guard lock(mutex_);
      for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const auto it = pending_.find({samples[i].sensor_id(), samples[i].stamp_ns()});
        if (it == pending_.end()) continue;
        latencies_us_.push_back(std::chrono::duration<double, std::micro>(now - it->second).count());
        pending_.erase(it);
      }
      reader_->return_loan(samples, infos);
    }
  }
}

LatencyStats LatencyProbe::summary(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    {
      const std::lock_guard lock(mutex_);
      if (latencies_us_.size() == sent_) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::lock_guard lock(mutex_);
  LatencyStats stats{.sent = sent_, .received = latencies_us_.size()};
  if (latencies_us_.empty()) return stats;
  std::vector<double> v = latencies_us_;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  stats.p50_us = at(0.5);
  stats.p90_us = at(0.9);
  stats.p99_us = at(0.99);
  stats.max_us = v.back();
  return stats;
}

}  // namespace mocap::clients
