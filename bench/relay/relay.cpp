// SPDX-License-Identifier: MIT
// mocap-relay: the raw Fast DDS round trip that mocap-replay --latency --baseline-domain and mocap-bench
// measure beside mocapd. It reads mocap/imu and answers every sample with a SegmentState carrying the same
// sensor id and stamp, with the daemon's reading pattern (mocap::dds::take_loop, one write per sample),
// the same QoS and transport, and no filter: the difference to mocapd is what the daemon itself costs.
// With --batch it reads mocap/imu_batch instead and answers each ImuBatch with one SegmentBatch (actor =
// hub) holding one SegmentState per sample: mocapd's batched message counts, every sample answered.
#include <algorithm>
#include <cstdio>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"

namespace {

void answer(mocap::SegmentState& state, const mocap::ImuSample& sample, std::uint64_t relayed) {
  state.segment(sample.sensor_id());
  state.sensor_id(sample.sensor_id());
  state.stamp_ns(sample.stamp_ns());
  state.accepted(relayed);
}

}  // namespace

int main(int argc, char** argv) {
  namespace program = mocap::program;
  CLI::App app{"mocap-relay: echo each mocap/imu sample as a mocap/segment SegmentState (latency baseline)"};
  program::add_conventions(app, "mocap-relay", "Runs until SIGINT/SIGTERM/SIGHUP.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  bool batch = false;
  app.add_flag("--batch", batch,
               "read mocap/imu_batch, answer each ImuBatch with one SegmentBatch on mocap/v2/segments");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  program::install_stop_signals();
  return mocap::clients::run_client("mocap-relay", [&] {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-relay");
    std::uint64_t relayed = 0;
    std::uint64_t failures = 0;
    mocap::SegmentState state;
    state.health(mocap::SEGMENT_OK);
    state.orientation().w(1.0);
    state.joint().w(1.0);
    const auto stop = [] { return program::stop_requested(); };
    eprosima::fastdds::dds::DataWriter* writer = nullptr;
    if (batch) {
      auto* reader = participant.make_reader<mocap::ImuBatchPubSubType>(mocap::dds::kImuBatchTopic,
                                                                        config.topics.imu_batch);
      writer = participant.make_writer<mocap::SegmentBatchPubSubType>(mocap::dds::kSegmentBatchTopic,
                                                                      config.topics.segments);
      mocap::SegmentBatch out;
      out.segments().reserve(mocap::SEGMENTS_LENGTH);
      mocap::dds::take_loop<mocap::ImuBatch>(
          *reader, nullptr, stop, [&](const mocap::ImuBatch& in, const auto& /*info*/) {
            out.actor(in.hub());
            // An ImuBatch may hold more samples than a SegmentBatch: then several answer it.
            const auto& samples = in.samples();
            for (std::size_t from = 0; from < samples.size(); from += mocap::SEGMENTS_LENGTH) {
              const std::size_t n = std::min<std::size_t>(mocap::SEGMENTS_LENGTH, samples.size() - from);
              out.segments().resize(n, state);
              for (std::size_t i = 0; i < n; ++i) answer(out.segments()[i], samples[from + i], ++relayed);
              out.batch(out.batch() + 1);
              if (!writer->write(&out)) ++failures;
            }
          });
    } else {
      auto* reader =
          participant.make_reader<mocap::ImuSamplePubSubType>(mocap::dds::kImuTopic, config.topics.imu);
      writer = participant.make_writer<mocap::SegmentStatePubSubType>(mocap::dds::kSegmentTopic,
                                                                      config.topics.segment);
      mocap::dds::take_loop<mocap::ImuSample>(*reader, nullptr, stop,
                                              [&](const mocap::ImuSample& sample, const auto& /*info*/) {
                                                answer(state, sample, ++relayed);
                                                if (!writer->write(&state)) ++failures;
                                              });
    }
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    std::fprintf(stderr, "mocap-relay: relayed %llu samples, %llu write failures\n",
                 static_cast<unsigned long long>(relayed), static_cast<unsigned long long>(failures));
    return program::kExitOk;
  });
}
