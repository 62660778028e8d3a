// SPDX-License-Identifier: MIT
// mocap-record: writes the SegmentState stream of one segment as t,qw,qx,qy,qz (t = stamp_ns * 1e-9).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <vector>

#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"

namespace fdds = eprosima::fastdds::dds;

int main(int argc, char** argv) {
  CLI::App app{"mocap-record: record one segment's orientation from mocap/segment to CSV"};
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::string segment;
  std::string out_path;
  std::uint64_t count = 0;
  double timeout_s = 0.0;
  std::string ready_file;
  app.add_option("--segment", segment, "segment name to record")->required();
  app.add_option("-o,--out", out_path, "output CSV (t,qw,qx,qy,qz)")->required();
  app.add_option("--count", count, "stop after this many samples (0 = until SIGINT/SIGTERM)");
  app.add_option("--timeout", timeout_s, "give up after this many seconds (0 = never); exit code 3");
  app.add_option("--ready-file", ready_file,
                 "created once a writer of mocap/segment is matched (for scripts)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-record"));
  mocap::clients::install_stop_signals();
  try {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-record");
    auto* reader = participant.make_reader<mocap::SegmentStatePubSubType>(mocap::dds::kSegmentTopic,
                                                                          config.topics.segment);
    fdds::WaitSet waitset;
    reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());

    std::vector<mocap::clients::OrientationRow> rows;
    const auto start = std::chrono::steady_clock::now();
    bool ready = ready_file.empty();
    bool timed_out = false;
    while (!mocap::clients::stop_requested() && (count == 0 || rows.size() < count)) {
      if (!ready && mocap::dds::wait_for_writers(*reader, 1, std::chrono::milliseconds(0))) {
        std::ofstream{ready_file} << "matched\n";
        ready = true;
      }
      if (timeout_s > 0 &&
          std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
        timed_out = true;
        break;
      }
      fdds::ConditionSeq active;
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 50'000'000));
      fdds::LoanableSequence<mocap::SegmentState> samples;
      fdds::SampleInfoSeq infos;
      while (reader->take(samples, infos, 512) == ReturnCode_t::RETCODE_OK) {
        for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
          if (!infos[i].valid_data || samples[i].segment() != segment) continue;
          rows.push_back({static_cast<double>(samples[i].stamp_ns()) * 1e-9,
                          mocap::clients::orientation_of(samples[i])});
        }
        reader->return_loan(samples, infos);
      }
    }
    mocap::clients::write_orientation_csv(out_path, rows);
    spdlog::info("wrote {} rows of segment '{}' to {}{}", rows.size(), segment, out_path,
                 timed_out ? " (timed out)" : "");
    return timed_out ? 3 : 0;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 2;
  }
}
