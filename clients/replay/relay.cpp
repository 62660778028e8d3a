// SPDX-License-Identifier: MIT
// mocap-relay: the raw Fast DDS round trip that mocap-replay --latency --baseline-domain measures beside
// mocapd. It reads mocap/imu and answers every sample with a SegmentState carrying the same sensor id and
// stamp, with the daemon's reading pattern (mocap::dds::take_loop, one write per sample), the same QoS and
// transport, and no filter: the difference to mocapd is what the daemon itself costs.
#include <cstdio>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"

int main(int argc, char** argv) {
  namespace program = mocap::program;
  CLI::App app{"mocap-relay: echo each mocap/imu sample as a mocap/segment SegmentState (latency baseline)"};
  program::add_conventions(app, "mocap-relay", "Runs until SIGINT/SIGTERM/SIGHUP.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  program::install_stop_signals();
  return mocap::clients::run_client("mocap-relay", [&] {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-relay");
    auto* reader =
        participant.make_reader<mocap::ImuSamplePubSubType>(mocap::dds::kImuTopic, config.topics.imu);
    auto* writer = participant.make_writer<mocap::SegmentStatePubSubType>(mocap::dds::kSegmentTopic,
                                                                          config.topics.segment);
    std::uint64_t relayed = 0;
    std::uint64_t failures = 0;
    mocap::SegmentState state;
    state.health(mocap::SEGMENT_OK);
    state.orientation().w(1.0);
    state.joint().w(1.0);
    mocap::dds::take_loop<mocap::ImuSample>(
        *reader, nullptr, [] { return program::stop_requested(); },
        [&](const mocap::ImuSample& sample, const auto& /*info*/) {
          state.segment(sample.sensor_id());
          state.sensor_id(sample.sensor_id());
          state.stamp_ns(sample.stamp_ns());
          state.accepted(++relayed);
          if (!writer->write(&state)) ++failures;
        });
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    std::fprintf(stderr, "mocap-relay: relayed %llu samples, %llu write failures\n",
                 static_cast<unsigned long long>(relayed), static_cast<unsigned long long>(failures));
    return program::kExitOk;
  });
}
