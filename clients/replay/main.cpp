// SPDX-License-Identifier: MIT
// mocap-replay: publishes recorded trials (the BROAD CSV layout) as ImuSample, one sensor id per file,
// merged in time order, at the recorded pace or as fast as the QoS lets it.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>
#include <vector>

#include "ImuSamplePubSubTypes.h"
#include "latency_probe.hpp"
#include "mocap/clients/dds_client.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"

namespace {

struct Source {
  std::string sensor_id;
  mocap::clients::Trial trial;
  std::size_t next = 0;
};

/// The source whose next row comes first in time, or nullptr when all are done.
Source* next_source(std::vector<Source>& sources) {
  Source* best = nullptr;
  for (auto& s : sources) {
    if (s.next >= s.trial.rows.size()) continue;
    if (best == nullptr || s.trial.rows[s.next].t < best->trial.rows[best->next].t) best = &s;
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocap-replay: publish recorded IMU trials (BROAD CSV layout) on mocap/imu"};
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::vector<std::string> sensors;
  std::vector<std::string> files;
  double speed = 1.0;
  int wait_readers = 1;
  double wait_timeout_s = 10.0;
  app.add_option("-s,--sensor", sensors, "sensor_id for each file, in order (repeat: one per file)")
      ->required()
      ->allow_extra_args(false);
  app.add_option("files", files, "trial CSV files")->required()->check(CLI::ExistingFile);
  app.add_option("--speed", speed, "1 = recorded pace, 2 = twice as fast, 0 = as fast as possible")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wait-readers", wait_readers, "wait for this many matched readers before sending");
  app.add_option("--wait-timeout", wait_timeout_s, "seconds to wait for readers and for acknowledgements");
  bool latency = false;
  app.add_flag("--latency", latency,
               "also subscribe to mocap/segment and report write -> SegmentState latency");
  CLI11_PARSE(app, argc, argv);
  if (sensors.size() != files.size()) {
    std::fprintf(stderr, "mocap-replay: %zu --sensor ids for %zu files: give one id per file\n",
                 sensors.size(), files.size());
    return 1;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-replay"));
  mocap::clients::install_stop_signals();
  try {
    const auto config = dds_options.load();
    std::vector<Source> sources;
    for (std::size_t i = 0; i < files.size(); ++i) {
      sources.push_back({sensors[i], mocap::clients::read_trial_csv(files[i]), 0});
    }
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-replay");
    auto* writer =
        participant.make_writer<mocap::ImuSamplePubSubType>(mocap::dds::kImuTopic, config.topics.imu);
    const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(wait_timeout_s * 1000));
    if (!mocap::dds::wait_for_readers(*writer, wait_readers, timeout)) {
      spdlog::error("no {} reader(s) of {} within {} s", wait_readers, mocap::dds::kImuTopic, wait_timeout_s);
      return 3;
    }
    std::optional<mocap::clients::LatencyProbe> probe;
    if (latency) {
      probe.emplace(participant, config.topics.segment);
      if (!probe->wait_matched(timeout)) {
        spdlog::error("no writer of {} within {} s", mocap::dds::kSegmentTopic, wait_timeout_s);
        return 3;
      }
    }
    const auto start = std::chrono::steady_clock::now();
    std::uint64_t sent = 0;
    std::uint64_t retries = 0;
    std::vector<std::uint32_t> seq(sources.size(), 0);
    while (Source* s = next_source(sources)) {
      if (mocap::clients::stop_requested()) break;
      const auto& row = s->trial.rows[s->next++];
      if (speed > 0.0) {
        std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(row.t / speed)));
      }
      auto wire = mocap::clients::to_wire(s->sensor_id, seq[static_cast<std::size_t>(s - sources.data())]++,
                                          row.sample);
      if (probe) probe->sending(s->sensor_id, wire.stamp_ns());
      // A reliable keep_all writer blocks on a full window; a false return means the readers are slow.
      while (!writer->write(&wire)) {
        if (++retries > 100 || mocap::clients::stop_requested()) {
          spdlog::error("write failed after {} retries at sample {}", retries, sent);
          return 4;
        }
      }
      ++sent;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto acked = writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(wait_timeout_s));
    spdlog::info("sent {} samples in {:.3f} s ({:.0f} samples/s), {} write retries{}", sent, elapsed,
                 elapsed > 0 ? static_cast<double>(sent) / elapsed : 0.0, retries,
                 acked == ReturnCode_t::RETCODE_OK ? "" : ", NOT all acknowledged");
    if (probe) spdlog::info("{}", probe->summary(timeout));
    return acked == ReturnCode_t::RETCODE_OK ? 0 : 5;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 2;
  }
}
