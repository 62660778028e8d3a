// SPDX-License-Identifier: MIT
// mocap-record --segment: the SegmentState stream of one segment as t,qw,qx,qy,qz (t = stamp_ns * 1e-9),
// appended as samples arrive and flushed every kFlushPeriod.
#include <spdlog/spdlog.h>

#include <fastdds/dds/core/condition/WaitSet.hpp>

#include "SegmentStatePubSubTypes.h"
#include "flush_period.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "mocap/record/record_file.hpp"
#include "mocap/wire/wire.hpp"
#include "modes.hpp"

namespace mocap::record {

namespace fdds = eprosima::fastdds::dds;

int record_segment(const server::ServerConfig& config, const std::string& segment,
                   const std::filesystem::path& out, const StopRules& stop) {
  RecordFile file(out, RecordFile::Mode::kReplace);
  file.append(clients::orientation_csv_header());
  file.flush();
  std::uint64_t rows = 0;
  // Whatever ended the recording, what was received is on disk.
  const auto finish = [&](int exit_code, const char* why) {
    try {
      file.close();
    } catch (const RecordError& e) {
      spdlog::critical("{}", e.what());
      return program::kExitRuntime;
    }
    spdlog::info("wrote {} rows of segment '{}' to {} ({})", rows, segment, out.string(), why);
    return exit_code;
  };

  dds::Participant participant(config.domain, config.transport, "mocap-record");
  auto* reader =
      participant.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic, config.topics.segment);
  fdds::WaitSet waitset;
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader->get_statuscondition());
  StopWatch watch(stop);
  FlushClock flush_clock;
  // Appends the samples of `segment` the reader holds, at most up to --count.
  const auto take_rows = [&] {
    const std::uint64_t before = rows;
    dds::take_available<mocap::SegmentState>(*reader, [&](const mocap::SegmentState& s, const auto&) {
      if (server::view(s.segment()) != segment || (stop.count > 0 && rows >= stop.count)) return;
      file.append(clients::orientation_csv_row(
          {static_cast<double>(s.stamp_ns()) * 1e-9, server::from_wire(s.orientation())}));
      ++rows;
    });
    if (rows > before) watch.received();
  };
  try {
    while (stop.count == 0 || rows < stop.count) {
      if (program::stop_requested()) {
        take_rows();  // what already arrived belongs in the file
        return finish(program::kExitOk, "signal");
      }
      if (watch.waiting_for_ready())
        watch.ready(dds::wait_for_writers(*reader, 1, std::chrono::milliseconds(0)));
      const auto expired = watch.expired();
      if (expired == StopWatch::Expired::kTimeout) return finish(program::kExitTimeout, "timed out");
      if (expired == StopWatch::Expired::kIdle) return finish(program::kExitOk, "idle");
      fdds::ConditionSeq active;
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 50'000'000));
      take_rows();
      if (flush_clock.due()) file.flush();
    }
    return finish(program::kExitOk, "count");
  } catch (const RecordError& e) {
    spdlog::critical("{}", e.what());
    return program::kExitRuntime;
  }
}

}  // namespace mocap::record
