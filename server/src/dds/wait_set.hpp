// SPDX-License-Identifier: MIT
// The ingest thread's WaitSet: what wakes it (a reader's data) and how long it waits.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>

namespace mocap::server {

/// Wakes `waitset` when `reader` has data.
inline void attach_data_available(eprosima::fastdds::dds::DataReader& reader,
                                  eprosima::fastdds::dds::WaitSet& waitset) {
  auto& condition = reader.get_statuscondition();
  condition.set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
  waitset.attach_condition(condition);
}

/// Waits on `waitset` until something arrives or `deadline`, a second from now at most.
inline void wait_until(eprosima::fastdds::dds::WaitSet& waitset,
                       std::chrono::steady_clock::time_point deadline) {
  const auto wait =
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
  eprosima::fastdds::dds::ConditionSeq active;
  waitset.wait(active,
               eprosima::fastrtps::Duration_t(0, static_cast<uint32_t>(std::max<std::int64_t>(
                                                     0, std::min<std::int64_t>(wait.count(), 999'999'999)))));
}

}  // namespace mocap::server
