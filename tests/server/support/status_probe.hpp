// SPDX-License-Identifier: MIT
// A reader of mocapd's ServerStatus that waits for a condition on its fields instead of sleeping: how the
// DDS tests know that mocapd has matched, accepted or answered something.
#pragma once

#include <chrono>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <functional>
#include <optional>
#include <string>

#include "ServerStatusPubSubTypes.h"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"

namespace mocap::test {

class StatusProbe {
 public:
  StatusProbe(dds::Participant& participant, const server::ServerConfig& config)
      : server_(config.name),
        reader_(
            participant.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config.topics.status)) {
    auto& arrived = reader_->get_statuscondition();
    arrived.set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
    waitset_.attach_condition(arrived);
  }

  /// The first status of the configuration's server for which `done` holds, received within `timeout`;
  /// nullopt otherwise (then last() tells what was seen).
  std::optional<mocap::ServerStatus> await(const std::function<bool(const mocap::ServerStatus&)>& done,
                                           std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      std::optional<mocap::ServerStatus> hit;
      dds::take_available<mocap::ServerStatus>(*reader_, [&](const mocap::ServerStatus& s, const auto&) {
        if (s.server() != server_) return;
        last_ = s;
        if (!hit && done(s)) hit = s;
      });
      if (hit) return hit;
      const auto left =
          std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      // Woken by the next status to arrive (or the deadline), not by a polling period.
      eprosima::fastdds::dds::ConditionSeq active;
      waitset_.wait(active,
                    eprosima::fastrtps::Duration_t(static_cast<int32_t>(left.count() / 1'000'000'000),
                                                   static_cast<uint32_t>(left.count() % 1'000'000'000)));
    }
  }

  /// Waits until mocapd's segment writer has matched `readers` readers. Matching is asymmetric: a reader
  /// that sees mocapd's writer may not be seen by it yet, and what mocapd publishes before then is lost to
  /// that reader (volatile).
  bool await_segment_readers(std::uint32_t readers, std::chrono::milliseconds timeout) {
    return await([&](const mocap::ServerStatus& s) { return s.segment_readers() >= readers; }, timeout)
        .has_value();
  }

  [[nodiscard]] const std::optional<mocap::ServerStatus>& last() const { return last_; }

 private:
  std::string server_;
  eprosima::fastdds::dds::DataReader* reader_;
  eprosima::fastdds::dds::WaitSet waitset_;  ///< wakes await() when a status arrives
  std::optional<mocap::ServerStatus> last_;
};

}  // namespace mocap::test
