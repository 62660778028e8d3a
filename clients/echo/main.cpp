// SPDX-License-Identifier: MIT
// mocap-echo: prints live segment angles (mocap/segment), skeleton frames or server status.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <numbers>

#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace {

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

const char* health_name(mocap::SegmentHealth h) {
  switch (h) {
    case mocap::SEGMENT_INITIALISING:
      return "initialising";
    case mocap::SEGMENT_OK:
      return "ok";
    case mocap::SEGMENT_STALE:
      return "stale";
  }
  return "?";
}

void print(const mocap::SegmentState& s) {
  std::printf("%-12s t=%.4f roll=%8.2f pitch=%8.2f yaw=%8.2f deg  %s accepted=%llu rejected=%llu\n",
              s.segment().c_str(), static_cast<double>(s.stamp_ns()) * 1e-9, deg(s.euler().roll()),
              deg(s.euler().pitch()), deg(s.euler().yaw()), health_name(s.health()),
              static_cast<unsigned long long>(s.accepted()), static_cast<unsigned long long>(s.rejected()));
}

void print(const mocap::SkeletonFrame& f) {
  std::printf("skeleton %s t=%.4f, %zu segments\n", f.skeleton().c_str(),
              static_cast<double>(f.stamp_ns()) * 1e-9, f.segments().size());
  for (const auto& s : f.segments()) print(s);
}

void print(const mocap::ServerStatus& st) {
  std::printf("status %s unknown_sensor_samples=%llu last_unknown=%s\n", st.server().c_str(),
              static_cast<unsigned long long>(st.unknown_sensor_samples()), st.last_unknown_sensor().c_str());
  for (const auto& s : st.sensors()) {
    std::printf(
        "  %s (%s) accepted=%llu non_finite=%llu out_of_range=%llu stamp_order=%llu seq_gaps=%llu "
        "gap_resets=%llu "
        "mag_dropped=%llu rate=%.1f Hz last_error=%s\n",
        s.sensor_id().c_str(), s.segment().c_str(), static_cast<unsigned long long>(s.accepted()),
        static_cast<unsigned long long>(s.rejected_non_finite()),
        static_cast<unsigned long long>(s.rejected_out_of_range()),
        static_cast<unsigned long long>(s.rejected_stamp_order()),
        static_cast<unsigned long long>(s.sequence_gaps()), static_cast<unsigned long long>(s.gap_resets()),
        static_cast<unsigned long long>(s.mag_dropped()), s.rate_hz(), s.last_error().c_str());
  }
}

/// Prints every sample of one topic until `count` were printed, the timeout, or a stop signal.
template <class PubSub, class T>
int echo(mocap::dds::Participant& participant, const char* topic, const mocap::dds::QosSpec& qos,
         std::uint64_t count, double timeout_s) {
  auto* reader = participant.make_reader<PubSub>(topic, qos);
  fdds::WaitSet waitset;
  reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(reader->get_statuscondition());
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t printed = 0;
  while (!mocap::clients::stop_requested() && (count == 0 || printed < count)) {
    if (timeout_s > 0 &&
        std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      return 3;
    }
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    fdds::LoanableSequence<T> samples;
    fdds::SampleInfoSeq infos;
    while (reader->take(samples, infos, 64) == ReturnCode_t::RETCODE_OK) {
      for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
        if (!infos[i].valid_data || (count != 0 && printed >= count)) continue;
        print(samples[i]);
        ++printed;
      }
      reader->return_loan(samples, infos);
    }
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocap-echo: print what mocapd publishes"};
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::string topic = "segment";
  std::uint64_t count = 0;
  double timeout_s = 0.0;
  app.add_option("--topic", topic, "segment, skeleton or status")
      ->check(CLI::IsMember({"segment", "skeleton", "status"}));
  app.add_option("--count", count, "exit after printing this many samples (0 = until SIGINT/SIGTERM)");
  app.add_option("--timeout", timeout_s, "give up after this many seconds (0 = never); exit code 3");
  CLI11_PARSE(app, argc, argv);
  mocap::clients::install_stop_signals();
  try {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-echo");
    if (topic == "segment") {
      return echo<mocap::SegmentStatePubSubType, mocap::SegmentState>(
          participant, mocap::dds::kSegmentTopic, config.topics.segment, count, timeout_s);
    }
    if (topic == "skeleton") {
      return echo<mocap::SkeletonFramePubSubType, mocap::SkeletonFrame>(
          participant, mocap::dds::kSkeletonTopic, config.topics.skeleton, count, timeout_s);
    }
    return echo<mocap::ServerStatusPubSubType, mocap::ServerStatus>(participant, mocap::dds::kStatusTopic,
                                                                    config.topics.status, count, timeout_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocap-echo: %s\n", e.what());
    return 2;
  }
}
