// SPDX-License-Identifier: MIT
// The one way mocap programs read a topic: take() loaned batches of kTakeBatch and hand every valid sample
// to a callback. take_available() is one turn (bounded, so a flood on one reader cannot starve a loop that
// has other work); take_loop() waits on the reader's data-available condition and repeats it.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <limits>

namespace mocap::dds {

/// Samples per take(): large enough that a 17-sensor hub at 1 kHz costs a few calls per millisecond, small
/// enough that a loaned batch stays in cache.
inline constexpr std::int32_t kTakeBatch = 256;

/// take()s what `reader` holds, at most `limit` samples, and calls `on_sample(const T&, const SampleInfo&)`
/// for each valid one. Returns how many samples were taken (valid or not): fewer than `limit` means the
/// reader is empty.
template <class T, class OnSample>
std::size_t take_available(eprosima::fastdds::dds::DataReader& reader, OnSample&& on_sample,
                           std::size_t limit = std::numeric_limits<std::size_t>::max()) {
  namespace fdds = eprosima::fastdds::dds;
  std::size_t taken = 0;
  while (taken < limit) {
    fdds::LoanableSequence<T> samples;
    fdds::SampleInfoSeq infos;
    const auto batch = static_cast<std::int32_t>(std::min<std::size_t>(limit - taken, kTakeBatch));
    if (reader.take(samples, infos, batch) != ReturnCode_t::RETCODE_OK) break;
    for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
      if (infos[i].valid_data) on_sample(samples[i], infos[i]);
    }
    taken += static_cast<std::size_t>(samples.length());
    reader.return_loan(samples, infos);
  }
  return taken;
}

/// Calls `on_sample(const T&, const SampleInfo&)` for every valid sample `reader` receives until `done()`
/// is true; `done` is checked after each wait, which ends on data, on `wake` (if given) or after `poll`.
template <class T, class Done, class OnSample>
void take_loop(eprosima::fastdds::dds::DataReader& reader, eprosima::fastdds::dds::GuardCondition* wake,
               Done&& done, OnSample&& on_sample,
               std::chrono::milliseconds poll = std::chrono::milliseconds(100)) {
  namespace fdds = eprosima::fastdds::dds;
  fdds::WaitSet waitset;
  reader.get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader.get_statuscondition());
  if (wake != nullptr) waitset.attach_condition(*wake);
  const auto poll_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(poll).count();
  const eprosima::fastrtps::Duration_t timeout(static_cast<std::int32_t>(poll_ns / 1'000'000'000),
                                               static_cast<std::uint32_t>(poll_ns % 1'000'000'000));
  fdds::ConditionSeq active;
  while (!done()) {
    waitset.wait(active, timeout);
    take_available<T>(reader, on_sample);
  }
}

}  // namespace mocap::dds
