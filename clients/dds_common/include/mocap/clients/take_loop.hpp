// SPDX-License-Identifier: MIT
// The reading pattern of mocapd, shared by the clients that measure it (mocap-relay, the latency probes):
// one thread waits on the reader's data-available condition (and a wake-up guard), then take()s loaned
// batches of 256 and hands every valid sample to a callback, with the time the batch was taken.
#pragma once

#include <chrono>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace mocap::clients {

inline constexpr std::int32_t kTakeBatch = 256;

/// Calls `on_sample(const T&, steady_clock::time_point taken)` for every valid sample `reader` receives
/// until `done()` is true; `done` is checked after each wait (woken by data, by `wake` if given, or every
/// 100 ms).
template <class T, class Done, class OnSample>
void take_loop(eprosima::fastdds::dds::DataReader& reader, eprosima::fastdds::dds::GuardCondition* wake,
               Done done, OnSample on_sample) {
  namespace fdds = eprosima::fastdds::dds;
  fdds::WaitSet waitset;
  reader.get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader.get_statuscondition());
  if (wake != nullptr) waitset.attach_condition(*wake);
  fdds::ConditionSeq active;
  while (!done()) {
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    fdds::LoanableSequence<T> samples;
    fdds::SampleInfoSeq infos;
    while (reader.take(samples, infos, kTakeBatch) == ReturnCode_t::RETCODE_OK) {
      const auto taken = std::chrono::steady_clock::now();
      for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
        if (infos[i].valid_data) on_sample(samples[i], taken);
      }
      reader.return_loan(samples, infos);
    }
  }
}

}  // namespace mocap::clients
