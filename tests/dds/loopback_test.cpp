// SPDX-License-Identifier: MIT
// In one process: ImuSample in, SegmentState out with the expected key and stamp; stop() drains.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "dds/daemon.hpp"
#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "status_probe.hpp"

namespace mocap::test {
namespace {

mocap::ImuSample wire_sample(const std::string& sensor, std::uint32_t seq) {
  mocap::ImuSample s;
  s.sensor_id(sensor);
  s.seq(seq);
  s.stamp_ns(1'000'000'000 + static_cast<std::int64_t>(seq) * 10'000'000);
  mocap::Vector3 gyro;
  gyro.x(0.1);
  s.gyro(gyro);
  mocap::Vector3 accel;
  accel.z(9.81);
  s.accel(accel);
  mocap::Vector3 mag;
  mag.y(20.0);
  mag.z(-40.0);
  s.mag(mag);
  return s;
}

TEST(Loopback, ImuSampleInSegmentStateOut) {
  const auto shm_before = fastdds_shm_files();
  {
    auto config = server::load_config(std::string(MOCAP_CONFIG_DIR) + "/broad_replay.yaml");
    config.domain = test_domain(0);
    server::Daemon daemon(config);
    daemon.start();

    dds::Participant participant(config.domain, config.transport, "loopback-test");
    auto* writer = participant.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, config.topics.imu);
    auto* reader =
        participant.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic, config.topics.segment);
    ASSERT_TRUE(dds::wait_for_readers(*writer, 1, std::chrono::seconds(5)));
    ASSERT_TRUE(dds::wait_for_writers(*reader, 1, std::chrono::seconds(5)));
    StatusProbe status(participant, config);
    ASSERT_TRUE(status.await_segment_readers(1, std::chrono::seconds(10)));
    constexpr std::uint32_t kCount = 50;
    for (std::uint32_t i = 0; i < kCount; ++i) {
      auto s = wire_sample(i % 2 == 0 ? "broad" : "broad2", i);
      ASSERT_TRUE(writer->write(&s));
    }
    ASSERT_EQ(writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)),
              ReturnCode_t::RETCODE_OK);
    // stop() right away: whatever mocapd holds unprocessed must still come out.
    daemon.stop();

    std::vector<mocap::SegmentState> got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (got.size() < kCount && std::chrono::steady_clock::now() < deadline) {
      mocap::SegmentState state;
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) got.push_back(state);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(got.size(), kCount);
    std::uint32_t imu = 0;
    std::uint32_t imu2 = 0;
    for (const auto& s : got) {
      const bool first = s.segment() == "imu";
      ASSERT_TRUE(first || s.segment() == "imu2") << s.segment();
      const std::uint32_t seq = first ? 2 * imu++ : 2 * imu2++ + 1;
      EXPECT_EQ(s.stamp_ns(), wire_sample("", seq).stamp_ns());
      EXPECT_EQ(s.sensor_id(), first ? "broad" : "broad2");
      const auto& q = s.orientation();
      EXPECT_NEAR(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z(), 1.0, 1e-12);
    }
    EXPECT_EQ(imu, kCount / 2);
    EXPECT_EQ(got.back().accepted(), kCount / 2);
  }
  expect_no_shm_leftovers(shm_before, test_domain(0));
}

}  // namespace
}  // namespace mocap::test
