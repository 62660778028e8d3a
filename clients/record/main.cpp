// SPDX-License-Identifier: MIT
// mocap-record: writes the SegmentState stream of one segment as t,qw,qx,qy,qz (t = stamp_ns * 1e-9).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/dds/wire.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace {

namespace program = mocap::program;

using Clock = std::chrono::steady_clock;

/// Appends every sample of `segment` that `reader` holds to `rows`; returns how many were appended.
std::size_t take_rows(fdds::DataReader& reader, const std::string& segment,
                      std::vector<mocap::clients::OrientationRow>& rows) {
  const std::size_t before = rows.size();
  mocap::dds::take_available<mocap::SegmentState>(reader, [&](const mocap::SegmentState& s, const auto&) {
    if (s.segment() == segment) {
      rows.push_back({static_cast<double>(s.stamp_ns()) * 1e-9, mocap::server::from_wire(s.orientation())});
    }
  });
  return rows.size() - before;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocap-record: record one segment's orientation from mocap/segment to CSV"};
  program::add_conventions(
      app, "mocap-record",
      "Stops on --count, --idle, --timeout or SIGINT/SIGTERM/SIGHUP; every row received is written on each "
      "of "
      "these paths, and on errors after recording started. Exits 0 when stopped by --count, --idle or a "
      "signal, 4 when --timeout expired first.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::string segment;
  std::string out_path;
  std::uint64_t count = 0;
  double idle_s = 0.0;
  double timeout_s = 0.0;
  std::string ready_file;
  app.add_option("--segment", segment, "segment name to record")->required();
  app.add_option("-o,--out", out_path, "output CSV (t,qw,qx,qy,qz)")->required();
  app.add_option("--count", count, "stop after this many samples (0 = no limit)");
  app.add_option("--idle", idle_s,
                 "stop once no new sample arrived for this many seconds, counted from the first sample "
                 "(0 = never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", timeout_s, "give up after this many seconds in all (0 = never); exit code 4")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--ready-file", ready_file,
                 "created once a writer of mocap/segment is matched (for scripts)");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-record"));
  program::install_stop_signals();
  std::vector<mocap::clients::OrientationRow> rows;
  // Writes what was received, whatever ended the recording.
  const auto finish = [&](int exit_code, const char* why) {
    try {
      mocap::clients::write_orientation_csv(out_path, rows);
    } catch (const std::exception& e) {
      spdlog::critical("{}", e.what());
      return program::kExitRuntime;
    }
    spdlog::info("wrote {} rows of segment '{}' to {} ({})", rows.size(), segment, out_path, why);
    return exit_code;
  };
  try {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-record");
    auto* reader = participant.make_reader<mocap::SegmentStatePubSubType>(mocap::dds::kSegmentTopic,
                                                                          config.topics.segment);
    fdds::WaitSet waitset;
    reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());

    const auto start = Clock::now();
    std::optional<Clock::time_point> last_sample;
    bool ready = ready_file.empty();
    while (count == 0 || rows.size() < count) {
      if (program::stop_requested()) {
        take_rows(*reader, segment, rows);  // what already arrived belongs in the file
        return finish(program::kExitOk, "signal");
      }
      if (!ready && mocap::dds::wait_for_writers(*reader, 1, std::chrono::milliseconds(0))) {
        std::ofstream{ready_file} << "matched\n";
        ready = true;
      }
      const auto now = Clock::now();
      if (timeout_s > 0 && now - start > std::chrono::duration<double>(timeout_s))
        return finish(program::kExitTimeout, "timed out");
      if (idle_s > 0 && last_sample && now - *last_sample > std::chrono::duration<double>(idle_s)) {
        return finish(program::kExitOk, "idle");
      }
      fdds::ConditionSeq active;
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 50'000'000));
      if (take_rows(*reader, segment, rows) > 0) last_sample = Clock::now();
    }
    rows.resize(std::min<std::size_t>(rows.size(), count));  // the last batch may go past --count
    return finish(program::kExitOk, "count");
  } catch (const mocap::server::ConfigErrors& e) {
    for (const auto& error : e.errors()) std::fprintf(stderr, "%s\n", error.text().c_str());
    return program::kExitConfig;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    if (!rows.empty()) finish(program::kExitRuntime, "error");
    return program::kExitRuntime;
  }
}
