// SPDX-License-Identifier: MIT
// The fault table (docs/reliability.md), one test per row, between real processes: mocapd as built, the
// hostile sensor or commander an in-test Fast DDS participant (SHM), the clients as built. Every wait is on a
// ServerStatus field or a process's exit, each bounded.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "reliability_support.hpp"

namespace mocap::test {
namespace {

/// What mocapd may log about unknown sensor ids in all, however many arrive (UnknownSensors' capacity 64:
/// each id once while remembered, and a bounded number of those forgotten and seen again).
constexpr std::size_t kUnknownLogLines = 64;  // UnknownSensors' budget a minute; the flood takes seconds

class FaultTable : public ::testing::Test {
 protected:
  void SetUp() override { shm_before_ = fastdds_shm_files(); }
  /// Every participant of this test is gone first: its port files go with it, and only what a process
  /// left behind remains.
  void TearDown() override {
    status_.reset();
    participant_.reset();
    daemon_.reset();
    if (domain_ >= 0) expect_no_shm_leftovers(shm_before_, domain_);
  }
  /// Starts mocapd on test `index`'s domain with the two-segment configuration (plus `extra`) and waits
  /// for its first status.
  void start(int index, const std::string& extra = {}) {
    domain_ = reliability_domain(index);
    config_path_ = write_config(dir_.path(), extra);
    config_ = server::load_config(config_path_);
    daemon_ = start_mocapd(dir_.path(), config_path_, domain_, dir_.path() / "calibration.yaml");
    participant_ = std::make_unique<dds::Participant>(domain_, config_.transport, "reliability-test");
    status_ = std::make_unique<StatusProbe>(*participant_, config_);
    ASSERT_TRUE(status_->await([](const auto&) { return true; }, 15s)) << daemon_->output();
  }
  /// SIGTERM: mocapd drains and exits 0 (it did not abort on what it was sent).
  void stop() {
    ASSERT_TRUE(daemon_->running()) << "mocapd died:\n" << daemon_->output();
    daemon_->signal(SIGTERM);
    EXPECT_EQ(daemon_->wait(15s), 0) << daemon_->output();
  }

  ScratchDir dir_;
  std::set<std::string> shm_before_;
  int domain_ = -1;
  std::string config_path_;
  server::ServerConfig config_;
  std::unique_ptr<ChildProcess> daemon_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<StatusProbe> status_;
};

// Row 1: one sample with a far-future stamp (and one at the very end of the stamp range) is rejected and
// counted, and the sensor is never locked out: every later sample in line is accepted.
TEST_F(FaultTable, FarFutureStampIsRejectedAndNeverLocksOut) {
  start(0);
  ImuWriter imu(*participant_, config_);
  ASSERT_TRUE(imu.wait_for_daemon());
  const std::int64_t t0 = 1'000'000'000;
  constexpr std::int64_t kStep = 10'000'000;
  std::uint32_t seq = 0;
  for (int k = 0; k < 100; ++k, ++seq) imu.send("imu-01", seq, t0 + k * kStep);
  imu.send("imu-01", seq++, t0 + 100 * kStep + 3'600'000'000'000'000);  // 41 days ahead
  for (int k = 100; k < 200; ++k, ++seq) imu.send("imu-01", seq, t0 + k * kStep);
  imu.send("imu-01", seq++, std::numeric_limits<std::int64_t>::max());
  for (int k = 200; k < 300; ++k, ++seq) imu.send("imu-01", seq, t0 + k * kStep);

  const auto status = status_->await(
      [](const auto& s) {
        const auto* imu01 = sensor(s, "imu-01");
        return imu01 != nullptr && imu01->accepted() + imu01->rejected_stamp_order() == 302;
      },
      15s);
  ASSERT_TRUE(status) << describe(status_->last());
  const auto* imu01 = sensor(*status, "imu-01");
  EXPECT_EQ(imu01->accepted(), 300u);
  EXPECT_EQ(imu01->rejected_stamp_order(), 2u);
  EXPECT_EQ(imu01->clock_resets(), 0u);
  EXPECT_NE(imu01->last_error().to_string().find("out of line"), std::string::npos)
      << imu01->last_error().to_string();
  stop();
}

// Row 2: a sensor reboots (its clock and seq start again from 0). After kResyncRun (5) consistent samples
// it is followed again: 4 rejected, one clock reset counted and logged once, the filter restarted. The
// skeleton frame brings it to the root's instant: its segment's stamp in the frame is the root's stamp
// on its own clock.
TEST_F(FaultTable, RebootedSensorIsResynchronisedAndBroughtToTheRootsInstant) {
  start(1);
  ImuWriter imu(*participant_, config_);
  ASSERT_TRUE(imu.wait_for_daemon());
  auto* skeleton =
      participant_->make_reader<mocap::SkeletonFramePubSubType>(dds::kSkeletonTopic, config_.topics.skeleton);
  constexpr std::int64_t kRootStart = 5'000'000'000'000;  // the root's clock: 5000 s since its boot
  constexpr std::int64_t kStep = 10'000'000;              // 100 Hz
  constexpr int kBefore = 150;                            // ticks before the reboot
  constexpr int kSilent = 20;                             // ticks the rebooting sensor is silent
  constexpr int kAfter = 250;                             // ticks after it
  auto next = Clock::now();
  for (int k = 0; k < kBefore + kSilent + kAfter; ++k) {
    const auto seq = static_cast<std::uint32_t>(k);
    imu.send("imu-01", seq, kRootStart + k * kStep);
    if (k < kBefore) {
      imu.send("imu-02", seq, kRootStart + k * kStep);
    } else if (k >= kBefore + kSilent) {
      const int j = k - kBefore - kSilent;  // after the reboot: seq and clock from 0
      imu.send("imu-02", static_cast<std::uint32_t>(j), j * kStep);
    }
    next += std::chrono::nanoseconds(kStep);
    std::this_thread::sleep_until(next);
  }
  const auto status = status_->await(
      [](const auto& s) {
        const auto* imu02 = sensor(s, "imu-02");
        return imu02 != nullptr && imu02->accepted() + imu02->rejected_stamp_order() == kBefore + kAfter;
      },
      15s);
  ASSERT_TRUE(status) << describe(status_->last());
  const auto* imu02 = sensor(*status, "imu-02");
  EXPECT_EQ(imu02->clock_resets(), 1u);
  EXPECT_EQ(imu02->rejected_stamp_order(), 4u);
  EXPECT_EQ(imu02->accepted(), static_cast<std::uint64_t>(kBefore + kAfter - 4));
  EXPECT_EQ(imu02->sequence_gaps(), 0u) << "a rebooted sensor's seq from 0 is not a gap";
  EXPECT_EQ(sensor(*status, "imu-01")->clock_resets(), 0u);

  // The last frame: both streaming when it was made (the stream ended less than stale_after_s before
  // it, or it is the last change). The rebooted clock reads (root stamp − kRootStart − the ticks before
  // the reboot and the silence).
  std::optional<mocap::SkeletonFrame> frame;
  ASSERT_TRUE(wait_until(
      [&] {
        dds::take_available<mocap::SkeletonFrame>(*skeleton, [&](const mocap::SkeletonFrame& f, const auto&) {
          if (f.segments().size() == 2 && f.segments()[0].health() == mocap::SEGMENT_OK &&
              f.segments()[1].health() == mocap::SEGMENT_OK && f.segments()[1].accepted() >= kBefore + 100)
            frame = f;
        });
        return frame.has_value();
      },
      10s))
      << "no skeleton frame with both segments streaming after the reboot";
  const std::int64_t shift = kRootStart + (kBefore + kSilent) * kStep;
  const std::int64_t expected = frame->stamp_ns() - shift;
  const std::int64_t actual = frame->segments()[1].stamp_ns();
  EXPECT_NEAR(static_cast<double>(actual - expected), 0.0, 25e6)
      << "frame " << frame->stamp_ns() << ": thigh at " << actual << ", expected " << expected;
  EXPECT_EQ(frame->segments()[0].stamp_ns(), frame->stamp_ns()) << "the root defines the frame's instant";
  stop();
  EXPECT_EQ(count_of(daemon_->output(), "its clock jumped"), 1u) << daemon_->output();
}

// Row 3: an unknown sensor id with invalid UTF-8 and a calibrate command with such a pose name. mocapd and
// the clients reading it (mocap-echo on status and on skeleton) stay up; the id is counted in
// ServerStatus.invalid_samples and logged escaped; the command is answered "rejected: ...".
TEST_F(FaultTable, InvalidUtf8IdAndPoseAreCountedEscapedAndRejected) {
  start(2);
  const std::string domain = std::to_string(domain_);
  ChildProcess status_echo(
      {MOCAP_ECHO_EXE, "--config", config_path_, "--domain", domain, "--topic", "status"},
      dir_.path() / "echo-status.log");
  ChildProcess skeleton_echo(
      {MOCAP_ECHO_EXE, "--config", config_path_, "--domain", domain, "--topic", "skeleton"},
      dir_.path() / "echo-skeleton.log");
  ASSERT_TRUE(status_->await([](const auto& s) { return s.skeleton_readers() >= 1; }, 15s))
      << describe(status_->last());
  ImuWriter imu(*participant_, config_);
  ASSERT_TRUE(imu.wait_for_daemon());
  const std::string bad_id = "\xff\xfe-imu\xc3";
  for (std::uint32_t k = 0; k < 50; ++k) {
    imu.send(bad_id, k, 1'000'000'000 + k * 10'000'000);
    imu.send("imu-01", k, 1'000'000'000 + k * 10'000'000);
  }
  const auto counted = status_->await(
      [](const auto& s) {
        return s.invalid_samples() == 50 && sensor(s, "imu-01") != nullptr &&
               sensor(s, "imu-01")->accepted() == 50;
      },
      15s);
  ASSERT_TRUE(counted) << describe(status_->last());
  EXPECT_EQ(counted->unknown_sensor_samples(), 0u) << "an invalid id is not an unknown sensor";

  auto* commands =
      participant_->make_writer<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command);
  ASSERT_TRUE(dds::wait_for_readers(*commands, 1, 15s));
  mocap::Command calibrate;
  calibrate.server(kServer);
  calibrate.id(4242);
  calibrate.kind(mocap::COMMAND_CALIBRATE_POSE);
  calibrate.argument(std::string("n\xc3(pose"));
  // Sent again each second until answered, like mocap-command (matching is not symmetric).
  std::optional<mocap::ServerStatus> answered;
  for (int attempt = 0; attempt < 10 && !answered; ++attempt) {
    commands->write(&calibrate);
    answered = status_->await([](const auto& s) { return s.last_command_id() == 4242; }, 1s);
  }
  ASSERT_TRUE(answered) << describe(status_->last());
  const std::string result = answered->last_command_result().to_string();
  EXPECT_TRUE(result.starts_with("rejected: argument 'n\\xc3(pose': not UTF-8")) << result;
  EXPECT_EQ(answered->actors()[0].calibration(), mocap::CALIBRATION_NONE);

  EXPECT_TRUE(status_echo.running()) << status_echo.output();
  EXPECT_TRUE(skeleton_echo.running()) << skeleton_echo.output();
  for (auto* echo : {&status_echo, &skeleton_echo}) {
    echo->signal(SIGTERM);
    EXPECT_EQ(echo->wait(10s), 0) << echo->output();
  }
  EXPECT_NE(status_echo.output().find("invalid=50"), std::string::npos) << status_echo.output();
  EXPECT_NE(status_echo.output().find("rejected: argument 'n\\\\xc3(pose'"), std::string::npos)
      << "the result is shown escaped once more by the client:\n"
      << status_echo.output();
  stop();
  const std::string log = daemon_->output();
  EXPECT_NE(log.find("invalid sensor id '\\xff\\xfe-imu\\xc3' (not UTF-8 at byte 0)"), std::string::npos)
      << log;
  EXPECT_EQ(log.find(bad_id), std::string::npos) << "raw bytes reached the log";
  const std::size_t invalid_lines = count_of(log, "invalid sensor id");
  std::printf("50 invalid ids: %zu log lines\n", invalid_lines);
  EXPECT_EQ(invalid_lines, 1u) << "one invalid id is logged a minute, however many turns the 50 take";
}

// An ImuBatch's ids are not filtered by mocap/imu's content filter: mocapd counts an unknown id and an
// invalid one of a batch as that filter does, and still ingests the good samples of the same batch.
TEST_F(FaultTable, BatchWithUnknownAndInvalidIdsCountsThemAndIngestsTheRest) {
  start(7);
  auto* writer =
      participant_->make_writer<mocap::ImuBatchPubSubType>(dds::kImuBatchTopic, config_.topics.imu);
  ASSERT_TRUE(dds::wait_for_readers(*writer, 1, 15s));
  mocap::ImuBatch batch;
  batch.hub("fault-table-hub");
  constexpr std::uint32_t kRounds = 50;
  for (std::uint32_t k = 0; k < kRounds; ++k) {
    const std::int64_t stamp = 1'000'000'000 + k * 10'000'000;
    for (const char* id : {"imu-01", "ghost", "\xff\xfe-imu\xc3", "imu-02"})
      batch.samples().push_back(at_rest(id, k, stamp));
  }
  ASSERT_TRUE(writer->write(&batch));
  const auto counted = status_->await(
      [](const auto& s) {
        return s.unknown_sensor_samples() == kRounds && s.invalid_samples() == kRounds &&
               sensor(s, "imu-01") != nullptr && sensor(s, "imu-01")->accepted() == kRounds &&
               sensor(s, "imu-02") != nullptr && sensor(s, "imu-02")->accepted() == kRounds;
      },
      15s);
  ASSERT_TRUE(counted) << describe(status_->last());
  EXPECT_EQ(counted->last_unknown_sensor(), "ghost");
  stop();
  EXPECT_NE(daemon_->output().find("invalid sensor id '\\xff\\xfe-imu\\xc3' (not UTF-8 at byte 0)"),
            std::string::npos)
      << daemon_->output();
}

// Row 4: more than 256 live unknown sensor ids on mocap/imu (mocapd's reader holds 256 instances). A real
// sensor that starts afterwards is accepted, because the reader's content filter keeps unknown ids out
// of its history; the unknown samples and the ids forgotten by the bounded table are counted.
TEST_F(FaultTable, UnknownIdFloodLeavesRoomForARealSensor) {
  start(3);
  constexpr int kUnknown = 300;
  ImuWriter imu(*participant_, config_, 4 * kUnknown);
  ASSERT_TRUE(imu.wait_for_daemon());
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < kUnknown; ++i) {
      char id[32];
      std::snprintf(id, sizeof id, "ghost-%03d", i);
      imu.send(id, static_cast<std::uint32_t>(round), 1'000'000'000 + round * 10'000'000);
    }
  }
  ASSERT_TRUE(status_->await([](const auto& s) { return s.unknown_sensor_samples() == 3 * kUnknown; }, 15s))
      << describe(status_->last());
  for (std::uint32_t k = 0; k < 100; ++k) imu.send("imu-02", k, 2'000'000'000 + k * 10'000'000);
  const auto status = status_->await(
      [](const auto& s) { return sensor(s, "imu-02") != nullptr && sensor(s, "imu-02")->accepted() == 100; },
      15s);
  ASSERT_TRUE(status) << describe(status_->last());
  EXPECT_EQ(status->unknown_sensor_samples(), 3u * kUnknown);
  // The table remembers fewer ids than arrived: every id beyond its capacity forgot an older one.
  EXPECT_GT(status->unknown_sensors_forgotten(), 0u);
  EXPECT_EQ(status->samples_rejected(), 0u) << "the reader refused samples for lack of room";
  EXPECT_EQ(status->samples_lost(), 0u);
  EXPECT_TRUE(status->last_unknown_sensor().to_string().starts_with("ghost-"));
  stop();
  // The log stays bounded whatever arrives and however slowly mocapd takes it (turns of the ingest loop):
  // unknown ids are reported once each while the table remembers them, at most kUnknownLogLines a minute.
  const std::size_t lines = count_of(daemon_->output(), "unknown sensor 'ghost-");
  std::printf("flood of %d ids x 3: %zu log lines about unknown sensors\n", kUnknown, lines);
  EXPECT_LE(lines, kUnknownLogLines);
}

// Row 5 (process level; tests/server/config_test.cpp has the unit tests): bad values give
// FILE:LINE: KEY errors, and `mocapd --check-config` exits 2 instead of aborting.
TEST(ConfigRow, CheckConfigNamesFileLineKeyAndExits2) {
  ScratchDir dir;
  const auto path = dir.path() / "bad.yaml";
  std::ofstream(path) << "server: { status_period_s: 1e-300, stale_after_s: .nan }\n"
                         "dds:\n"
                         "  udp: { interfaces: [[1, 2]] }\n"
                         "  domain: 1e400\n"
                         "skeleton: { segments: [ { name: pelvis, sensor: imu-01 } ] }\n";
  ChildProcess check({MOCAPD_EXE, "--config", path.string(), "--check-config"}, dir.path() / "check.log");
  EXPECT_EQ(check.wait(15s), 2) << check.output();
  const std::string out = check.output();
  const std::string file = path.string();
  EXPECT_NE(out.find(file + ":1: server.status_period_s: must be >= 0.05 and <= 3600, got '1e-300'"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(file + ":1: server.stale_after_s: "), std::string::npos) << out;
  EXPECT_NE(out.find(file + ":3: dds.udp.interfaces: "), std::string::npos) << out;
  EXPECT_NE(out.find(file + ":4: dds.domain: "), std::string::npos) << out;
}

// Row 6: the calibration file is a directory, or has a non-scalar key: mocapd starts uncalibrated, serves,
// and says why in actors[0].calibration_message.
TEST_F(FaultTable, BrokenCalibrationFileStartsUncalibratedAndSaysWhy) {
  domain_ = reliability_domain(4);
  config_path_ = write_config(dir_.path());
  config_ = server::load_config(config_path_);
  participant_ = std::make_unique<dds::Participant>(domain_, config_.transport, "reliability-test");
  status_ = std::make_unique<StatusProbe>(*participant_, config_);
  const auto directory = dir_.path() / "calibration-dir.yaml";
  std::filesystem::create_directories(directory);
  const auto non_scalar = dir_.path() / "non-scalar.yaml";
  std::ofstream(non_scalar) << "pose: npose\nheading_deg: 0\nmountings:\n  [imu-01, imu-02]: [1, 0, 0, 0]\n";
  for (const auto& [file, why] :
       {std::pair{directory, std::string("a directory")}, std::pair{non_scalar, std::string("mountings")}}) {
    SCOPED_TRACE(file);
    daemon_ = start_mocapd(dir_.path(), config_path_, domain_, file, file.stem().string());
    const auto status = status_->await(
        [](const auto& s) {
          return s.actors().size() == 1 && s.actors()[0].calibration_message().size() > 0;
        },
        15s);
    ASSERT_TRUE(status) << describe(status_->last()) << daemon_->output();
    const std::string message = status->actors()[0].calibration_message().to_string();
    EXPECT_TRUE(message.starts_with("not calibrated: " + file.string())) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
    EXPECT_EQ(status->actors()[0].calibration(), mocap::CALIBRATION_NONE);
    // It serves: a sample is accepted.
    ImuWriter imu(*participant_, config_);
    ASSERT_TRUE(imu.wait_for_daemon());
    imu.send("imu-01", 0, 1'000'000'000);
    EXPECT_TRUE(status_->await([](const auto& s) { return sensor(s, "imu-01")->accepted() == 1; }, 15s))
        << describe(status_->last());
    stop();
    status_ = std::make_unique<StatusProbe>(*participant_, config_);  // forget the first daemon's status
  }
}

// Row 7: the calibration cannot be saved because its directory is not writable: `mocap-command
// reset-heading` exits 5 and prints "not saved: ...". As root (which writes anywhere) the directory is
// made read-only by a read-only bind mount in a mount namespace of mocapd's own (unshare -m), so nothing
// outside the test sees it; otherwise by its mode.
TEST_F(FaultTable, UnwritableCalibrationDirectoryMakesResetHeadingExit5) {
  domain_ = reliability_domain(5);
  config_path_ = write_config(dir_.path());
  config_ = server::load_config(config_path_);
  const auto locked = dir_.path() / "locked";
  std::filesystem::create_directories(locked);
  std::vector<std::string> prefix;
  if (geteuid() == 0) {
    prefix = {"/usr/bin/unshare",
              "-m",
              "/bin/sh",
              "-c",
              "mount --bind \"$0\" \"$0\" && mount -o remount,bind,ro \"$0\" && exec \"$@\"",
              locked.string()};
  } else {
    ASSERT_EQ(chmod(locked.c_str(), 0555), 0);
  }
  daemon_ = start_mocapd(dir_.path(), config_path_, domain_, locked / "calibration.yaml", "mocapd", prefix);
  participant_ = std::make_unique<dds::Participant>(domain_, config_.transport, "reliability-test");
  status_ = std::make_unique<StatusProbe>(*participant_, config_);
  ASSERT_TRUE(status_->await([](const auto&) { return true; }, 15s)) << daemon_->output();
  ChildProcess command({MOCAP_COMMAND_EXE, "--config", config_path_, "--domain", std::to_string(domain_),
                        "--timeout", "20", "reset-heading"},
                       dir_.path() / "command.log");
  EXPECT_EQ(command.wait(30s), 5) << command.output() << daemon_->output();
  EXPECT_NE(command.output().find("reset-heading: not saved: cannot save calibration to " +
                                  (locked / "calibration.yaml").string()),
            std::string::npos)
      << command.output();
  EXPECT_FALSE(std::filesystem::exists(locked / "calibration.yaml"));
  stop();
  chmod(locked.c_str(), 0755);
}

// Overload: sensors that send faster than mocapd can take (two writers with no pace, their samples a
// millisecond apart in sensor time, for kFloodS). Skeleton frames and status keep their pace within a few
// periods, a command sent during the flood is answered, and the overload shows in ServerStatus
// (overloaded_turns; the full reader's refusals as samples_rejected).
TEST_F(FaultTable, InputBeyondCapacityKeepsFramesStatusAndCommandsFlowing) {
  constexpr auto kFloodS = 4s;
  constexpr auto kMeasureFrom = 500ms;  // of the flood: the writers have filled mocapd's reader by then
  start(6);
  auto* skeleton =
      participant_->make_reader<mocap::SkeletonFramePubSubType>(dds::kSkeletonTopic, config_.topics.skeleton);
  auto* commands =
      participant_->make_writer<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command);
  ASSERT_TRUE(dds::wait_for_readers(*commands, 1, 15s));
  std::vector<std::unique_ptr<ImuWriter>> writers;
  for (int i = 0; i < 2; ++i) {
    writers.push_back(std::make_unique<ImuWriter>(*participant_, config_));
    ASSERT_TRUE(writers.back()->wait_for_daemon());
  }

  std::atomic<bool> flooding{true};
  std::vector<std::thread> flood;
  for (int i = 0; i < 2; ++i) {
    flood.emplace_back([&, i] {
      const std::string id = i == 0 ? "imu-01" : "imu-02";
      for (std::uint32_t k = 0; flooding.load(); ++k)
        writers[i]->send(id, k, 1'000'000'000 + k * 1'000'000LL);
    });
  }
  const auto start_of_flood = Clock::now();
  const auto measure_from = start_of_flood + kMeasureFrom;
  const auto end_of_flood = start_of_flood + kFloodS;
  Clock::duration longest_frame_gap{};
  Clock::duration longest_status_gap{};
  std::optional<Clock::time_point> last_frame;
  std::optional<Clock::time_point> last_status;
  std::optional<Clock::duration> answered_after;
  std::optional<Clock::time_point> command_sent;
  std::uint64_t frames = 0;
  std::optional<mocap::ServerStatus> last_seen;
  // Woken by a frame or a status (their arrival times are the figures), or when the command is due.
  auto* status =
      participant_->make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config_.topics.status);
  eprosima::fastdds::dds::WaitSet waitset;
  for (auto* reader : {skeleton, status}) {
    reader->get_statuscondition().set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());
  }
  const auto command_at = start_of_flood + kFloodS / 2;
  for (auto now = Clock::now(); now < end_of_flood; now = Clock::now()) {
    if (!command_sent && now >= command_at) {
      mocap::Command record;
      record.server(kServer);
      record.id(606);
      record.kind(mocap::COMMAND_RECORD_START);
      record.argument("flood");
      commands->write(&record);
      command_sent = now;
    }
    const auto wake = std::chrono::duration_cast<std::chrono::nanoseconds>(
        (command_sent ? end_of_flood : std::min(end_of_flood, command_at)) - now);
    eprosima::fastdds::dds::ConditionSeq active;
    waitset.wait(active,
                 eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(wake.count() / 1'000'000'000),
                                                static_cast<std::uint32_t>(wake.count() % 1'000'000'000)));
    now = Clock::now();
    const std::size_t new_frames =
        dds::take_available<mocap::SkeletonFrame>(*skeleton, [](const auto&, const auto&) {});
    bool new_status = false;
    dds::take_available<mocap::ServerStatus>(*status, [&](const mocap::ServerStatus& s, const auto&) {
      if (s.server() != kServer) return;
      if (command_sent && !answered_after && s.last_command_id() == 606) answered_after = now - *command_sent;
      last_seen = s;
      new_status = true;
    });
    if (now >= measure_from) {
      frames += new_frames;
      if (new_frames > 0 && last_frame) longest_frame_gap = std::max(longest_frame_gap, now - *last_frame);
      if (new_status && last_status) longest_status_gap = std::max(longest_status_gap, now - *last_status);
    }
    if (new_frames > 0) last_frame = now;
    if (new_status) last_status = now;
  }
  flooding = false;
  for (auto& t : flood) t.join();
  const auto ms = [](Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
  ASSERT_TRUE(last_seen.has_value());
  std::printf(
      "flood: %llu frames in %.1f s, longest gap %.0f ms between frames and %.0f ms between statuses; "
      "command answered after %.0f ms; overloaded_turns %llu, samples_rejected %llu, accepted %llu + %llu\n",
      static_cast<unsigned long long>(frames), ms(kFloodS - kMeasureFrom) / 1000.0, ms(longest_frame_gap),
      ms(longest_status_gap), answered_after ? ms(*answered_after) : -1.0,
      static_cast<unsigned long long>(last_seen->overloaded_turns()),
      static_cast<unsigned long long>(last_seen->samples_rejected()),
      static_cast<unsigned long long>(sensor(*last_seen, "imu-01")->accepted()),
      static_cast<unsigned long long>(sensor(*last_seen, "imu-02")->accepted()));
  // Frames every 1/30 s and status every 0.1 s: allow a few periods for a loaded machine. Under ASan turns
  // bounded by 2048 samples alone leave 275 ms between frames; bounded by time too, 44-51 ms.
  EXPECT_LT(ms(longest_frame_gap), 200.0);
  EXPECT_LT(ms(longest_status_gap), 400.0);
  ASSERT_TRUE(answered_after.has_value()) << describe(last_seen);
  EXPECT_LT(ms(*answered_after), 1000.0);
  EXPECT_EQ(last_seen->last_command_result(), "done");
  EXPECT_GT(last_seen->overloaded_turns(), 0u) << "the flood did not exceed what mocapd takes";
  stop();
}

}  // namespace
}  // namespace mocap::test
