// SPDX-License-Identifier: MIT
// mocap-replay --latency: the time from write(ImuSample) to the SegmentState that includes it, matched by
// (sensor_id, stamp_ns), taken on one host with one steady clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "mocap/clients/latency_histogram.hpp"
#include "mocap/dds/participant.hpp"

namespace mocap::clients {

class LatencyProbe {
 public:
  LatencyProbe(dds::Participant& participant, const dds::QosSpec& segment_qos);
  ~LatencyProbe();
  LatencyProbe(const LatencyProbe&) = delete;
  LatencyProbe& operator=(const LatencyProbe&) = delete;

  /// Waits until mocapd's SegmentState writer is matched.
  bool wait_matched(std::chrono::milliseconds timeout);
  /// Call right before writing the sample.
  void sending(const std::string& sensor_id, std::int64_t stamp_ns);
  /// Waits up to `timeout` for a reply to every sample sent, then summarises the latencies.
  LatencyStats summary(std::chrono::milliseconds timeout);

 private:
  using Clock = std::chrono::steady_clock;
  void receive_loop();

  eprosima::fastdds::dds::DataReader* reader_;
  eprosima::fastdds::dds::GuardCondition stop_;
  std::mutex mutex_;
  std::map<std::pair<std::string, std::int64_t>, Clock::time_point> pending_;
  LatencyHistogram histogram_;
  std::size_t sent_ = 0;
  std::thread thread_;
};

}  // namespace mocap::clients
