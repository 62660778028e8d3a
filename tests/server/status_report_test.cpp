// SPDX-License-Identifier: MIT
// make_status() and AcceptedRates without a participant: every input lands in its ServerStatus field.
#include "dds/status_report.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "still_sample.hpp"

namespace mocap::server {
namespace {

class StatusReportTest : public ::testing::Test {
 protected:
  StatusReportTest()
      : config_(load_config(std::string(MOCAP_CONFIG_DIR) + "/broad_replay.yaml")), bank_(config_, 0) {}
  ServerConfig config_;
  FilterBank bank_;  // segments imu (sensor broad), imu2 (sensor broad2)
};

TEST_F(StatusReportTest, EveryInputLandsInItsField) {
  for (std::uint32_t seq = 0; seq < 4; ++seq) bank_.push("broad", seq, test::still_sample(seq), 0);
  const std::vector<double> rates{8.0, 0.0};
  StatusInputs in{.server = "mocapd-replay",
                  .wall_ns = 42,
                  .now_ns = 0,
                  .unknown = {.samples = 5, .forgotten = 1, .invalid = 2, .last = "ghost"},
                  .samples_lost = 7,
                  .samples_rejected = 3,
                  .overloaded_turns = 9,
                  .segment_readers = 1,
                  .segment_batch_readers = 2,
                  .skeleton_readers = 4,
                  .actors = {},
                  .last_command_id = 11,
                  .last_command_result = "accepted",
                  .recording = true,
                  .take = "walk"};
  in.actors.push_back(
      {&config_.actors[0].skeleton.name, &bank_, CalibrationPhase::kHoldPose, "hold still", rates});
  const mocap::ServerStatus status = make_status(in);
  EXPECT_EQ(status.server(), "mocapd-replay");
  EXPECT_EQ(status.wall_ns(), 42);
  EXPECT_EQ(status.unknown_sensor_samples(), 5U);
  EXPECT_EQ(status.unknown_sensors_forgotten(), 1U);
  EXPECT_EQ(status.invalid_samples(), 2U);
  EXPECT_EQ(status.last_unknown_sensor(), "ghost");
  EXPECT_EQ(status.samples_lost(), 7U);
  EXPECT_EQ(status.samples_rejected(), 3U);
  EXPECT_EQ(status.overloaded_turns(), 9U);
  EXPECT_EQ(status.segment_readers(), 1U);
  EXPECT_EQ(status.segment_batch_readers(), 2U);
  EXPECT_EQ(status.skeleton_readers(), 4U);
  EXPECT_EQ(status.last_command_id(), 11U);
  EXPECT_EQ(status.last_command_result(), "accepted");
  EXPECT_TRUE(status.recording());
  EXPECT_EQ(status.take(), "walk");
  ASSERT_EQ(status.actors().size(), 1U);
  EXPECT_EQ(status.actors()[0].actor(), "broad");
  EXPECT_EQ(status.actors()[0].calibration(), mocap::CALIBRATION_HOLD_POSE);
  EXPECT_EQ(status.actors()[0].calibration_message(), "hold still");
  ASSERT_EQ(status.sensors().size(), 2U);
  EXPECT_EQ(status.sensors()[0].sensor_id(), "broad");
  EXPECT_EQ(status.sensors()[0].segment(), "imu");
  EXPECT_EQ(status.sensors()[0].actor(), "broad");
  EXPECT_EQ(status.sensors()[0].rate_hz(), 8.0);
  EXPECT_EQ(status.sensors()[0].accepted(), 4U);
  EXPECT_EQ(status.sensors()[1].sensor_id(), "broad2");
  EXPECT_EQ(status.sensors()[1].accepted(), 0U);
}

TEST_F(StatusReportTest, RatesCountTheSamplesAcceptedSinceTheLastStatus) {
  AcceptedRates rates;
  for (std::uint32_t seq = 0; seq < 6; ++seq) bank_.push("broad", seq, test::still_sample(seq), 0);
  auto measured = rates.measure(bank_, 2.0);
  ASSERT_EQ(measured.size(), 2U);
  EXPECT_EQ(measured[0], 3.0);
  EXPECT_EQ(measured[1], 0.0);
  bank_.push("broad", 6, test::still_sample(6), 0);
  measured = rates.measure(bank_, 0.5);
  EXPECT_EQ(measured[0], 2.0);
  EXPECT_EQ(rates.measure(bank_, 0.0)[0], 0.0);  // no period: no rate
}

}  // namespace
}  // namespace mocap::server
