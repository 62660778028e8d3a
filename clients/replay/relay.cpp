// SPDX-License-Identifier: MIT
// mocap-relay: the raw Fast DDS round trip that mocap-replay --latency --baseline-domain measures beside
// mocapd. It reads mocap/imu and answers every sample with a SegmentState carrying the same sensor id and
// stamp, with the daemon's reading pattern (WaitSet, take() in batches of 256, one write per sample), the
// same QoS and transport, and no filter: the difference to mocapd is what the daemon itself costs.
#include <cstdio>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/clients/take_loop.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mocap-relay: echo each mocap/imu sample as a mocap/segment SegmentState (latency baseline)"};
  app.footer("Runs until SIGINT/SIGTERM. Exit codes: 0 stopped by a signal, 1 bad command line, 2 error.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  if (const auto rc = mocap::clients::parse_command_line(app, argc, argv)) return *rc;
  mocap::clients::install_stop_signals();
  try {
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
    mocap::clients::take_loop<mocap::ImuSample>(
        *reader, nullptr, [] { return mocap::clients::stop_requested(); },
        [&](const mocap::ImuSample& sample, auto /*taken*/) {
          state.segment(sample.sensor_id());
          state.sensor_id(sample.sensor_id());
          state.stamp_ns(sample.stamp_ns());
          state.accepted(++relayed);
          if (!writer->write(&state)) ++failures;
        });
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    std::fprintf(stderr, "mocap-relay: relayed %llu samples, %llu write failures\n",
                 static_cast<unsigned long long>(relayed), static_cast<unsigned long long>(failures));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocap-relay: %s\n", e.what());
    return 2;
  }
}
