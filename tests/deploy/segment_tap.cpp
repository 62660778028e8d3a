// SPDX-License-Identifier: MIT
// mocap_segment_tap: the hot-standby test's viewer. It reads mocap/v2/segment with the configuration's QoS
// (EXCLUSIVE for a standby pair) and writes every sample it takes, as it takes it, to a CSV:
//   recv_ns,writer,segment,stamp_ns,calibrated,qw,qx,qy,qz
// recv_ns is CLOCK_MONOTONIC (the machine's, the same in every network namespace), writer the GUID of the
// DataWriter the sample came from, so the test can tell the primary's samples from the standby's and time the
// switch. Until SIGTERM; touches --ready-file once it has matched --writers writers.
#include <fastrtps/rtps/common/Guid.h>

#include <algorithm>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/wire/wire.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace program = mocap::program;

int main(int argc, char** argv) {
  CLI::App app{"mocap_segment_tap: every mocap/v2/segment sample taken, with its arrival time and writer"};
  program::add_conventions(app, "mocap_segment_tap", "Exits 0 after SIGINT/SIGTERM.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::string out_path;
  std::string ready_path;
  int writers = 1;
  app.add_option("--out", out_path, "CSV to write")->required();
  app.add_option("--ready-file", ready_path, "touched once --writers writers matched")->required();
  app.add_option("--writers", writers, "writers to match before --ready-file")->check(CLI::PositiveNumber);
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  program::install_stop_signals();
  return mocap::clients::run_client("mocap_segment_tap", [&] {
    const auto config = dds_options.load();
    std::FILE* out = std::fopen(out_path.c_str(), "w");
    if (out == nullptr) throw std::runtime_error("cannot write " + out_path);
    std::fprintf(out, "recv_ns,writer,segment,stamp_ns,calibrated,qw,qx,qy,qz\n");
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-segment-tap");
    auto* reader = participant.make_reader<mocap::SegmentStatePubSubType>(mocap::dds::kSegmentTopic,
                                                                          config.topics.segment);
    fdds::WaitSet waitset;
    reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());
    bool ready = false;
    auto last_flush = std::chrono::steady_clock::now();
    // The GUID text of each writer seen (two: the primary's and the standby's).
    std::vector<std::pair<eprosima::fastrtps::rtps::InstanceHandle_t, std::string>> writer_names;
    while (!program::stop_requested()) {
      if (!ready && mocap::dds::wait_for_writers(*reader, writers, std::chrono::milliseconds(0))) {
        std::ofstream(ready_path) << "ready\n";
        ready = true;
      }
      fdds::ConditionSeq active;
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 20'000'000));
      // When the reader counted a writer alive or dead: the moment a failover should begin.
      if (fdds::LivelinessChangedStatus live;
          reader->get_liveliness_changed_status(live) == ReturnCode_t::RETCODE_OK &&
          (live.alive_count_change != 0 || live.not_alive_count_change != 0)) {
        std::fprintf(stderr, "liveliness at %lld: %d alive, %d not alive\n",
                     static_cast<long long>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::steady_clock::now().time_since_epoch())
                                                .count()),
                     live.alive_count, live.not_alive_count);
      }
      mocap::dds::take_available<mocap::SegmentState>(
          *reader, [&](const mocap::SegmentState& s, const fdds::SampleInfo& info) {
            const auto recv_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::steady_clock::now().time_since_epoch())
                                     .count();
            auto known = std::find_if(writer_names.begin(), writer_names.end(),
                                      [&](const auto& w) { return w.first == info.publication_handle; });
            if (known == writer_names.end()) {
              eprosima::fastrtps::rtps::GUID_t guid;
              eprosima::fastrtps::rtps::iHandle2GUID(guid, info.publication_handle);
              std::ostringstream text;
              text << guid;
              known = writer_names.emplace(writer_names.end(), info.publication_handle, text.str());
            }
            const std::string& writer = known->second;
            const auto& q = s.orientation();
            std::fprintf(out, "%lld,%s,%s,%lld,%d,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(recv_ns),
                         writer.c_str(), std::string(mocap::server::view(s.segment())).c_str(),
                         static_cast<long long>(s.stamp_ns()), s.calibrated() ? 1 : 0, q.w(), q.x(), q.y(),
                         q.z());
          });
      if (std::chrono::steady_clock::now() - last_flush > std::chrono::milliseconds(100)) {
        std::fflush(out);
        last_flush = std::chrono::steady_clock::now();
      }
    }
    if (std::fclose(out) != 0) throw std::runtime_error("cannot write " + out_path);
    return program::kExitOk;
  });
}
