// SPDX-License-Identifier: MIT
// SIGHUP to a running mocapd (a real process, SHM): what may change while running is applied and logged,
// what needs a restart is named and left alone, a broken file changes nothing, and mocapd keeps serving.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>

#include "ImuSamplePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::test {
namespace {

/// One segment, a fast status, the given ingest limit and skeleton rate.
void write_config(const std::filesystem::path& path, double gyro_max, double skeleton_rate_hz,
                  double init_time, const std::string& extra = {}) {
  std::ofstream(path)
      << "server: { name: reload-test, log_level: info, status_period_s: 0.1, skeleton_rate_hz: "
      << skeleton_rate_hz << " }\n"
      << "dds: { transport: shm }\n"
      << "ingest: { gyro_max: " << gyro_max << " }\n"
      << "filter: { type: robust_two_stage_ekf, init_time: " << init_time << " }\n"
      << "skeleton:\n  name: actor\n  segments:\n    - { name: pelvis, sensor: s1 }\n"
      << extra;
}

TEST(ConfigReload, SighupAppliesWhatCanChangeAndNamesWhatNeedsARestart) {
  const ScratchDir dir;
  const auto config_path = dir.path() / "reload.yaml";
  write_config(config_path, 40.0, 30.0, 3.0);
  const auto config = server::load_config(config_path);
  const int domain = test_domain(9);
  ChildProcess mocapd({MOCAPD_EXE, "--config", config_path.string(), "--domain", std::to_string(domain),
                       "--calibration-file", (dir.path() / "calibration.yaml").string()},
                      dir.path() / "mocapd.log");

  dds::Participant participant(domain, config.transport, "reload-test");
  auto* writer = participant.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, config.topics.imu);
  auto* status_reader =
      participant.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config.topics.status);
  ASSERT_TRUE(dds::wait_for_readers(*writer, 1, std::chrono::seconds(15))) << mocapd.output();

  mocap::ServerStatus latest;
  bool have_status = false;
  const auto take_status = [&] {
    dds::take_available<mocap::ServerStatus>(*status_reader, [&](const mocap::ServerStatus& s, const auto&) {
      if (!s.sensors().empty()) {
        latest = s;
        have_status = true;
      }
    });
  };
  std::uint32_t seq = 0;
  // 2 rad/s about x: within the first limit (40), above the reloaded one (1).
  const auto send = [&](int count) {
    for (int i = 0; i < count; ++i, ++seq) {
      filters::ImuSample s;
      s.stamp_ns = 1'000'000'000 + static_cast<std::int64_t>(seq) * 10'000'000;
      s.gyr_S = {2.0, 0.0, 0.0};
      s.acc_S = {0.0, 0.0, 9.81};
      s.mag_S = {0.0, 20.0, -40.0};
      auto wire = server::to_wire("s1", seq, s);
      writer->write(&wire);
    }
  };
  const auto status_shows = [&](const std::function<bool(const mocap::SensorStatus&)>& condition) {
    return wait_until(
        [&] {
          send(5);
          take_status();
          return have_status && condition(latest.sensors()[0]);
        },
        std::chrono::seconds(15));
  };
  const auto log_has = [&](const std::string& text) {
    return wait_for_output(mocapd, text, std::chrono::seconds(15));
  };

  ASSERT_TRUE(status_shows([](const auto& s) { return s.accepted() >= 20; })) << mocapd.output();
  EXPECT_EQ(latest.sensors()[0].rejected_out_of_range(), 0u);

  // A lower gyro limit and another init_time (reloadable), another skeleton rate (not).
  write_config(config_path, 1.0, 20.0, 1.0);
  mocapd.signal(SIGHUP);
  EXPECT_TRUE(log_has("reload: applied ingest.gyro_max = 1 (was 40)")) << mocapd.output();
  EXPECT_TRUE(log_has("reload: applied skeleton.segments.pelvis.filter.init_time = 1 (was 3)"))
      << mocapd.output();
  EXPECT_TRUE(log_has("reload: needs a restart: server.skeleton_rate_hz = 20 (running 30)"))
      << mocapd.output();
  EXPECT_TRUE(log_has("reload: segment pelvis: new filter parameters")) << mocapd.output();
  const auto accepted_before = latest.sensors()[0].accepted();
  ASSERT_TRUE(status_shows([](const auto& s) { return s.rejected_out_of_range() >= 20; })) << mocapd.output();
  EXPECT_LE(latest.sensors()[0].accepted(), accepted_before + 10);  // only those in flight at the reload

  // A file with an error: logged, nothing changes, mocapd keeps serving.
  write_config(config_path, 40.0, 30.0, 3.0, "bogus_key: 1\n");
  mocapd.signal(SIGHUP);
  EXPECT_TRUE(log_has("the running configuration stays")) << mocapd.output();
  EXPECT_TRUE(log_has("bogus_key")) << mocapd.output();
  const auto rejected_before = latest.sensors()[0].rejected_out_of_range();
  ASSERT_TRUE(status_shows([&](const auto& s) { return s.rejected_out_of_range() >= rejected_before + 20; }))
      << "the old limit must still hold\n"
      << mocapd.output();
  EXPECT_TRUE(mocapd.running());

  mocapd.signal(SIGTERM);
  EXPECT_EQ(mocapd.wait(std::chrono::seconds(15)), 0) << mocapd.output();
}

}  // namespace
}  // namespace mocap::test
