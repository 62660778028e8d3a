// SPDX-License-Identifier: MIT
// mocap/v2/calibration (hot standby): a daemon takes the calibration of a stronger daemon of its actor and
// nothing else; its own write never replaces a stronger sample its reader has not taken yet (which a key
// of actor alone would let happen); and a standby mocapd adopts its primary's calibration and saves it.
#include <gtest/gtest.h>

#include "dds/calibration_channel.hpp"
#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/server/calibration_file.hpp"

namespace mocap::test {
namespace {

/// One domain per in-process test (`index` 0..2), so that ctest may run them side by side (each counts its
/// readers and samples exactly).
int channel_domain(int index) { return kCalibrationTopicDomains.at(index); }

server::Calibration calibration(double heading_rad, double turn_rad) {
  server::Calibration c;
  c.pose = "npose";
  c.heading_rad = heading_rad;
  for (int i = 1; i <= 17; ++i) {
    const double half = 0.5 * turn_rad * i;
    c.mountings[(i < 10 ? "imu-0" : "imu-") + std::to_string(i)] = {std::cos(half), 0.0, std::sin(half), 0.0};
  }
  return c;
}

void expect_same(const server::Calibration& a, const server::Calibration& b) {
  EXPECT_EQ(a.pose, b.pose);
  EXPECT_EQ(a.heading_rad, b.heading_rad);
  ASSERT_EQ(a.mountings.size(), b.mountings.size());
  for (const auto& [sensor, q] : a.mountings) {
    ASSERT_TRUE(b.mountings.contains(sensor)) << sensor;
    EXPECT_EQ(q, b.mountings.at(sensor)) << sensor;
  }
}

/// Waits until `reader` holds at least `count` samples not taken yet.
bool wait_for_unread(eprosima::fastdds::dds::DataReader& reader, std::uint64_t count,
                     std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (reader.get_unread_count(false) < count) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

TEST(CalibrationTopic, OwnWriteKeepsAStrongerUntakenSample) {
  const int domain = channel_domain(0);
  const dds::TransportSpec shm;
  dds::Participant primary_host(domain, shm, "calibration-primary");
  dds::Participant standby_host(domain, shm, "calibration-standby");
  dds::Participant others_host(domain, shm, "calibration-others");
  server::CalibrationChannel primary(primary_host, "mocapd-primary", "actor1", 200);
  server::CalibrationChannel standby(standby_host, "mocapd-standby", "actor1", 100);
  server::CalibrationChannel weaker(others_host, "mocapd-weaker", "actor1", 50);
  server::CalibrationChannel other_actor(others_host, "mocapd-other", "actor2", 300);
  // Every writer has matched the four readers (its own participant's included).
  for (auto* channel : {&primary, &standby, &weaker, &other_actor})
    ASSERT_TRUE(dds::wait_for_readers(channel->writer(), 4, std::chrono::seconds(10)));

  const auto primarys = calibration(0.3, 0.05);
  ASSERT_TRUE(primary.publish(primarys));
  ASSERT_TRUE(weaker.publish(calibration(-1.0, 0.2)));
  ASSERT_TRUE(other_actor.publish(calibration(2.0, 0.3)));
  ASSERT_TRUE(wait_for_unread(standby.reader(), 3, std::chrono::seconds(10)));
  // The standby's own write lands in its own reader too, beside (not over) the primary's untaken sample.
  ASSERT_TRUE(standby.publish(calibration(1.0, 0.1)));
  ASSERT_TRUE(wait_for_unread(standby.reader(), 4, std::chrono::seconds(10)))
      << "the standby's own write replaced a sample its reader had not taken yet";

  std::vector<std::string> problems;
  const auto taken = standby.take(problems);
  EXPECT_TRUE(problems.empty());
  ASSERT_EQ(taken.size(), 1u) << "only the stronger daemon of the same actor counts";
  EXPECT_EQ(taken[0].server, "mocapd-primary");
  EXPECT_EQ(taken[0].strength, 200);
  expect_same(taken[0].calibration, primarys);
  // The primary hears nobody stronger.
  EXPECT_TRUE(primary.take(problems).empty());
}

// Why the strength is part of the key: a write to the same instance replaces the sample a keep_last 1 reader
// has not taken yet. Two daemons of equal strength share an instance, as any two would with a key of actor
// alone, and the earlier sample is gone.
TEST(CalibrationTopic, ASameKeyWriteReplacesAnUntakenSample) {
  const int domain = channel_domain(1);
  const dds::TransportSpec shm;
  dds::Participant first_host(domain, shm, "calibration-first");
  dds::Participant reader_host(domain, shm, "calibration-reader");
  server::CalibrationChannel first(first_host, "mocapd-first", "actor1", 200);
  server::CalibrationChannel second(reader_host, "mocapd-second", "actor1", 200);
  server::CalibrationChannel reader(reader_host, "mocapd-reader", "actor1", 100);
  ASSERT_TRUE(dds::wait_for_readers(first.writer(), 3, std::chrono::seconds(10)));
  ASSERT_TRUE(dds::wait_for_readers(second.writer(), 3, std::chrono::seconds(10)));
  ASSERT_TRUE(first.publish(calibration(0.3, 0.05)));
  ASSERT_TRUE(wait_for_unread(reader.reader(), 1, std::chrono::seconds(10)));
  const auto seconds = calibration(1.0, 0.1);
  ASSERT_TRUE(second.publish(seconds));
  // Acknowledged by every reader: the reader holds it.
  ASSERT_TRUE(second.writer().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)) ==
              ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(reader.reader().get_unread_count(false), 1u);
  std::vector<std::string> problems;
  const auto taken = reader.take(problems);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].server, "mocapd-second") << "the first daemon's untaken sample was replaced";
}

TEST(CalibrationTopic, UnusableCalibrationIsReportedNotAdopted) {
  const int domain = channel_domain(2);
  const dds::TransportSpec shm;
  dds::Participant rogue_host(domain, shm, "calibration-rogue");
  dds::Participant standby_host(domain, shm, "calibration-standby");
  server::CalibrationChannel rogue(rogue_host, "rogue", "actor1", 400);
  server::CalibrationChannel standby(standby_host, "mocapd-standby", "actor1", 100);
  ASSERT_TRUE(dds::wait_for_readers(rogue.writer(), 2, std::chrono::seconds(10)));
  auto broken = calibration(0.0, 0.1);
  broken.mountings["imu-03"] = {2.0, 0.0, 0.0, 0.0};
  ASSERT_TRUE(rogue.publish(broken));
  ASSERT_TRUE(wait_for_unread(standby.reader(), 1, std::chrono::seconds(10)));
  std::vector<std::string> problems;
  EXPECT_TRUE(standby.take(problems).empty());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("mounting of 'imu-03': not a unit quaternion"), std::string::npos)
      << problems[0];
}

/// config/full_body.yaml as daemon `name` of a hot-standby pair with `strength`, over shared memory.
std::string standby_config(const ScratchDir& dir, const std::string& name, int strength) {
  const auto out = dir.path() / (name + ".yaml");
  rewrite_config(std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml", out, [&](std::string& line) {
    if (line.starts_with("server: ")) line = "server: { name: " + name + " }";
    if (line.starts_with("  transport: shm")) {
      line = "  transport: shm\n  ownership_strength: " + std::to_string(strength) +
             "\n  liveliness_lease_s: 0.1";
    }
  });
  return out.string();
}

// Two real mocapd: the standby, started with a calibration of its own, adopts the one the primary loaded
// from its file (transient_local: it started first) and saves it; the primary keeps its own.
TEST(CalibrationTopic, StandbyAdoptsThePrimarysCalibrationAndSavesIt) {
  ScratchDir dir;
  const std::string domain = std::to_string(test_domain(10));
  const auto primary_file = dir.path() / "primary.calibration.yaml";
  const auto standby_file = dir.path() / "standby.calibration.yaml";
  const auto primarys = calibration(0.7, 0.04);
  server::save_calibration(primary_file, primarys);
  server::save_calibration(standby_file, calibration(-0.2, 0.09));
  const auto daemon = [&](const std::string& name, int strength, const std::filesystem::path& file) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{MOCAPD_EXE, "--config", standby_config(dir, name, strength), "--domain",
                                 domain, "--calibration-file", file.string()},
        dir.path() / (name + ".log"));
  };
  auto primary = daemon("mocapd-primary", 200, primary_file);
  ASSERT_TRUE(wait_for_output(*primary, "running: 17 segments", std::chrono::seconds(20)))
      << primary->output();
  auto standby = daemon("mocapd-standby", 100, standby_file);
  const std::string adopted = "calibration of mocapd-primary (strength 200, npose) adopted";
  ASSERT_TRUE(wait_for_output(*standby, adopted, std::chrono::seconds(20))) << standby->output();
  standby->signal(SIGTERM);
  EXPECT_EQ(standby->wait(std::chrono::seconds(15)), 0) << standby->output();
  primary->signal(SIGTERM);
  EXPECT_EQ(primary->wait(std::chrono::seconds(15)), 0) << primary->output();
  expect_same(*server::load_calibration(standby_file), primarys);
  expect_same(*server::load_calibration(primary_file), primarys);
  EXPECT_EQ(primary->output().find("adopted"), std::string::npos) << "the primary took a weaker calibration";
}

}  // namespace
}  // namespace mocap::test
