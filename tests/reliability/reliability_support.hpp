// SPDX-License-Identifier: MIT
// Shared by the reliability tests (label "reliability", and "soak"): a small mocapd configuration, mocapd
// as a child process, an in-test Fast DDS participant that plays the hostile sensor or commander, and the
// status probe (status_probe.hpp) that waits on ServerStatus fields instead of sleeping.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "CommandPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"
#include "mocap_test_domains.hpp"
#include "status_probe.hpp"

namespace mocap::test {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// The domain of reliability test `index` (tests/test_domains.cmake lists the indexes).
inline int reliability_domain(int index) { return kReliabilityDomains.at(index); }

/// The server's name in every configuration written here.
inline const std::string kServer = "mocapd-rel";

/// A two-segment actor (pelvis on imu-01, the root; thigh_l on imu-02) with reliable keep_all input and
/// output, so that every count is exact; status every 0.1 s, so that waiting on it is quick. `extra` is
/// appended (further top-level keys). Returns the path.
inline std::string write_config(const std::filesystem::path& dir, const std::string& extra = {},
                                const std::string& transport = "transport: shm") {
  const auto path = dir / "reliability.yaml";
  std::ofstream(path) << "server: { name: " << kServer
                      << R"(, skeleton_rate_hz: 30, status_period_s: 0.1, stale_after_s: 0.5 }
dds: { domain: 0, )" << transport
                      << R"( }
topics:
  imu:      { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  segment:  { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
skeleton:
  name: actor
  segments:
    - { name: pelvis,  sensor: imu-01, parent: ~,      length: 0.10, direction: up, offset: [0, 0, 0.96] }
    - { name: thigh_l, sensor: imu-02, parent: pelvis, length: 0.45, direction: down, offset: [0, 0.09, 0] }
)" << extra;
  return path.string();
}

/// mocapd on `config` and `domain` with its log in `dir`/`name`.log; `calibration` is its
/// --calibration-file. `prefix` runs before it (e.g. unshare).
inline std::unique_ptr<ChildProcess> start_mocapd(const std::filesystem::path& dir, const std::string& config,
                                                  int domain, const std::filesystem::path& calibration,
                                                  const std::string& name = "mocapd",
                                                  std::vector<std::string> prefix = {}) {
  std::vector<std::string> argv = std::move(prefix);
  argv.insert(argv.end(), {MOCAPD_EXE, "--config", config, "--domain", std::to_string(domain),
                           "--calibration-file", calibration.string()});
  return std::make_unique<ChildProcess>(argv, dir / (name + ".log"));
}

/// The sensor named `id` in `status`, or nullptr.
inline const mocap::SensorStatus* sensor(const mocap::ServerStatus& status, std::string_view id) {
  for (const auto& s : status.sensors()) {
    if (s.sensor_id() == std::string(id)) return &s;
  }
  return nullptr;
}

/// A status field as text for failure messages: "(no status)" when there is none.
inline std::string describe(const std::optional<mocap::ServerStatus>& status) {
  if (!status) return "(no status)";
  std::string out = "invalid=" + std::to_string(status->invalid_samples()) +
                    " unknown=" + std::to_string(status->unknown_sensor_samples()) +
                    " forgotten=" + std::to_string(status->unknown_sensors_forgotten()) + " result='" +
                    status->last_command_result().to_string() + "'";
  for (const auto& a : status->actors())
    out += " calibration_message='" + a.calibration_message().to_string() + "'";
  for (const auto& s : status->sensors()) {
    out += " [" + s.sensor_id().to_string() + " accepted=" + std::to_string(s.accepted()) +
           " stamp_order=" + std::to_string(s.rejected_stamp_order()) +
           " clock_resets=" + std::to_string(s.clock_resets()) +
           " gap_resets=" + std::to_string(s.gap_resets()) + " stale=" + std::to_string(s.stale()) + "]";
  }
  return out;
}

/// A sample of a sensor at rest, z up, with a magnetometer: what any filter accepts.
inline mocap::ImuSample at_rest(const std::string& id, std::uint32_t seq, std::int64_t stamp_ns) {
  mocap::ImuSample s;
  s.sensor_id(id);
  s.seq(seq);
  s.stamp_ns(stamp_ns);
  s.gyro().x(0.001);
  s.accel().z(9.81);
  s.mag().x(20.0);
  s.mag().z(-40.0);
  return s;
}

/// A sensor (or many) written from the test: ImuSample on mocap/imu with whatever id, seq and stamp.
class ImuWriter {
 public:
  /// `max_instances`: keys the writer may hold (more than mocapd's reader, for the flood test).
  ImuWriter(dds::Participant& participant, const server::ServerConfig& config, int max_instances = 256)
      : ImuWriter(participant, with_instances(config.topics.imu, max_instances)) {}
  /// A writer of its own QoS (e.g. keep_last, which never blocks on a reader that died).
  ImuWriter(dds::Participant& participant, const dds::QosSpec& qos)
      : writer_(participant.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, qos)) {}
  [[nodiscard]] bool wait_for_daemon() { return dds::wait_for_readers(*writer_, 1, 15s); }

  /// at_rest(id, seq, stamp_ns).
  bool send(const std::string& id, std::uint32_t seq, std::int64_t stamp_ns) {
    auto s = at_rest(id, seq, stamp_ns);
    return writer_->write(&s);
  }

 private:
  static dds::QosSpec with_instances(dds::QosSpec qos, int max_instances) {
    qos.max_instances = max_instances;
    return qos;
  }
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Sends `samples` samples of `id` at `rate_hz` from `first_stamp_ns` and `first_seq`, paced like a
/// sensor (the pace is the sensor's, not a wait for a result).
inline void stream(ImuWriter& writer, const std::string& id, std::uint32_t first_seq,
                   std::int64_t first_stamp_ns, int samples, double rate_hz = 100.0) {
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
  auto next = Clock::now();
  for (int k = 0; k < samples; ++k) {
    writer.send(id, first_seq + static_cast<std::uint32_t>(k), first_stamp_ns + k * period.count());
    next += period;
    std::this_thread::sleep_until(next);
  }
}

/// Occurrences of `needle` in `text`.
inline std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

}  // namespace mocap::test
