// SPDX-License-Identifier: MIT
// Faults between processes (docs/reliability.md): mocapd killed with SIGKILL mid-stream and started again, a
// sensor that stops and comes back, a replay killed mid-stream, a stop with killed clients' readers matched.
// mocapd and the clients as built, on SHM; every wait is on a ServerStatus field, a file or a process, each
// bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>

#include "mocap/clients/trial_csv.hpp"
#include "reliability_support.hpp"

namespace mocap::test {
namespace {

/// A calibration file for both sensors of write_config()'s actor, in mocapd's own format.
void write_calibration(const std::filesystem::path& path) {
  std::ofstream(path)
      << "pose: \"npose\"\nheading_deg: 30\nmountings:\n"
         "  \"imu-01\": [1, 0, 0, 0]\n  \"imu-02\": [0.70710678118654757, 0, 0, 0.70710678118654757]\n";
}

bool calibration_loaded(const mocap::ServerStatus& s) {
  return s.actors().size() == 1 && s.actors()[0].calibration() == mocap::CALIBRATION_DONE &&
         s.actors()[0].calibration_message().to_string().starts_with("loaded 2 of 2 mountings (npose)");
}

/// imu-01 and imu-02 streaming at 100 Hz on a thread of their own, one clock, until destroyed.
class StreamingSensors {
 public:
  explicit StreamingSensors(ImuWriter& imu)
      : thread_([this, &imu] {
          constexpr std::int64_t kStep = 10'000'000;
          auto next = Clock::now();
          for (std::uint32_t k = 0; streaming_.load(); ++k) {
            const std::int64_t stamp = 1'000'000'000 + static_cast<std::int64_t>(k) * kStep;
            imu.send("imu-01", k, stamp);
            imu.send("imu-02", k, stamp);
            last_stamp_.store(stamp);
            next += std::chrono::nanoseconds(kStep);
            std::this_thread::sleep_until(next);
          }
        }) {}
  ~StreamingSensors() { stop(); }
  StreamingSensors(const StreamingSensors&) = delete;
  StreamingSensors& operator=(const StreamingSensors&) = delete;
  void stop() {
    streaming_.store(false);
    if (thread_.joinable()) thread_.join();
  }
  /// The stamp of the last sample sent, ns.
  [[nodiscard]] std::int64_t last_stamp() const { return last_stamp_.load(); }

 private:
  std::atomic<bool> streaming_{true};
  std::atomic<std::int64_t> last_stamp_{0};
  std::thread thread_;
};

/// The stamps (s) of a mocap-record CSV.
std::vector<double> recorded_stamps(const std::filesystem::path& csv) {
  std::vector<double> t;
  for (const auto& row : clients::read_orientation_csv(csv)) t.push_back(row.t);
  return t;
}

// SIGKILL to mocapd while a sensor streams and a viewer (mocap-echo on the skeleton) and a recorder
// (mocap-record) are attached. Started again, mocapd reloads its calibration file and serves the same
// clients, which never restarted: the recorder's file holds rows from both daemons' lives, the viewer
// printed frames after the restart.
TEST(ProcessFaults, KilledDaemonRestartsAndClientsContinue) {
  ScratchDir dir;
  const int domain = reliability_domain(10);
  // The killed daemon could not remove its /dev/shm files: that is what `fastdds shm clean` is for.
  const ShmLeftoversRemoval killed_daemons_files(domain);
  const std::string config_path = write_config(dir.path());
  const auto config = server::load_config(config_path);
  const auto calibration = dir.path() / "calibration.yaml";
  write_calibration(calibration);
  auto daemon = start_mocapd(dir.path(), config_path, domain, calibration, "mocapd-1");
  dds::Participant participant(domain, config.transport, "reliability-test");
  StatusProbe status(participant, config);
  ASSERT_TRUE(status.await(calibration_loaded, 15s)) << describe(status.last()) << daemon->output();

  const std::string d = std::to_string(domain);
  const auto ready = dir.path() / "record.ready";
  ChildProcess record({MOCAP_RECORD_EXE, "--config", config_path, "--domain", d, "--segment", "pelvis",
                       "--out", (dir.path() / "pelvis.csv").string(), "--ready-file", ready.string()},
                      dir.path() / "record.log");
  ChildProcess viewer({MOCAP_ECHO_EXE, "--config", config_path, "--domain", d, "--topic", "skeleton"},
                      dir.path() / "viewer.log");
  ASSERT_TRUE(wait_for_file(ready, 15s)) << record.output();
  ASSERT_TRUE(
      status.await([](const auto& s) { return s.segment_readers() >= 1 && s.skeleton_readers() >= 1; }, 15s))
      << describe(status.last());

  // The sensor streams on its own thread through the whole test, at 100 Hz. Like a real sensor it never
  // waits for a reader: keep_last, so that the killed daemon's reader (matched until its lease runs out)
  // cannot block it; reliable, to match mocapd's reliable reader.
  dds::QosSpec sensor_qos = config.topics.imu;
  sensor_qos.history = dds::History::kKeepLast;
  ImuWriter imu(participant, sensor_qos);
  ASSERT_TRUE(imu.wait_for_daemon());
  StreamingSensors sensors(imu);
  ASSERT_TRUE(status.await(
      [](const auto& s) { return sensor(s, "imu-01") != nullptr && sensor(s, "imu-01")->accepted() >= 100; },
      15s))
      << describe(status.last());

  daemon->signal(SIGKILL);
  ASSERT_EQ(daemon->wait(5s), -SIGKILL);
  const double killed_at_s = static_cast<double>(sensors.last_stamp()) * 1e-9;
  const std::size_t viewer_mark = viewer.output().size();
  auto restarted = start_mocapd(dir.path(), config_path, domain, calibration, "mocapd-2");
  // A new daemon: its status counts from 0 again, with the calibration loaded from the file.
  const auto serving = status.await(
      [](const auto& s) {
        return calibration_loaded(s) && sensor(s, "imu-01") != nullptr &&
               sensor(s, "imu-01")->accepted() >= 100 && sensor(s, "imu-01")->accepted() < 1000 &&
               s.segment_readers() >= 1 && s.skeleton_readers() >= 1;
      },
      20s);
  ASSERT_TRUE(serving) << describe(status.last()) << restarted->output();
  EXPECT_TRUE(sensor(*serving, "imu-01")->calibrated());
  // Every sample the new daemon accepts after that status reaches the recorder (its writer had matched
  // it); 150 more are over 100 after killed_at_s + 0.5 s however long the restart took.
  const auto matched_at = sensor(*serving, "imu-01")->accepted();
  ASSERT_TRUE(status.await(
      [&](const auto& s) {
        const auto* streamed = sensor(s, "imu-01");
        return streamed != nullptr && streamed->accepted() >= matched_at + 150;
      },
      15s))
      << describe(status.last());
  // The viewer shows frames of the new daemon (its frame counter starts again).
  EXPECT_TRUE(wait_until(
      [&] { return viewer.output().find("skeleton actor frame ", viewer_mark) != std::string::npos; }, 15s))
      << viewer.output().substr(viewer_mark);
  sensors.stop();
  EXPECT_TRUE(record.running()) << record.output();
  EXPECT_TRUE(viewer.running()) << viewer.output();
  record.signal(SIGTERM);
  ASSERT_EQ(record.wait(10s), 0) << record.output();
  viewer.signal(SIGTERM);
  EXPECT_EQ(viewer.wait(10s), 0) << viewer.output();
  restarted->signal(SIGTERM);
  EXPECT_EQ(restarted->wait(15s), 0) << restarted->output();

  const auto stamps = recorded_stamps(dir.path() / "pelvis.csv");
  const auto after =
      std::count_if(stamps.begin(), stamps.end(), [&](double t) { return t > killed_at_s + 0.5; });
  const auto before = std::count_if(stamps.begin(), stamps.end(), [&](double t) { return t <= killed_at_s; });
  EXPECT_GE(before, 100) << "rows from the first daemon";
  EXPECT_GE(after, 100) << "rows from the restarted daemon, in the same recorder";
}

// A sensor that stops is stale within stale_after_s (0.5 s) of its last sample, not before, and is
// accepted again at once when it comes back (the silence restarts its filter: gap_resets).
TEST(ProcessFaults, SensorThatStopsIsStaleAndAcceptedAgainAtOnce) {
  const auto shm_before = fastdds_shm_files();
  ScratchDir dir;
  const int domain = reliability_domain(11);
  const std::string config_path = write_config(dir.path());
  const auto config = server::load_config(config_path);
  auto daemon = start_mocapd(dir.path(), config_path, domain, dir.path() / "calibration.yaml");
  {
    dds::Participant participant(domain, config.transport, "reliability-test");
    StatusProbe status(participant, config);
    ImuWriter imu(participant, config);
    ASSERT_TRUE(imu.wait_for_daemon());
    constexpr std::int64_t kStep = 10'000'000;
    stream(imu, "imu-01", 0, 1'000'000'000, 100);
    const auto stopped = Clock::now();
    ASSERT_TRUE(status.await([](const auto& s) { return sensor(s, "imu-01")->accepted() == 100; }, 10s))
        << describe(status.last());
    const auto stale = status.await([](const auto& s) { return sensor(s, "imu-01")->stale(); }, 10s);
    const double stale_after = std::chrono::duration<double>(Clock::now() - stopped).count();
    ASSERT_TRUE(stale) << describe(status.last());
    EXPECT_GE(stale_after, config.stale_after_s - 0.05) << "stale too early";
    // stale_after_s, plus a status period and delivery, on a loaded machine.
    EXPECT_LE(stale_after, config.stale_after_s + 1.0);
    EXPECT_EQ(sensor(*stale, "imu-01")->accepted(), 100u);

    // Back after the silence, its stamps as far on, and at least a step past ingest.dt_max_s (the silence can
    // be a little shorter: stale may be seen from stale_after_s - 0.05 s): the first sample is accepted.
    const auto silent_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - stopped).count();
    const auto dt_max_ns = static_cast<std::int64_t>(std::llround(config.ingest.dt_max_s * 1e9));
    const std::int64_t back = 1'000'000'000 + 99 * kStep + std::max(silent_ns, dt_max_ns + kStep);
    imu.send("imu-01", 100, back);
    const auto again =
        status.await([](const auto& s) { return sensor(s, "imu-01")->accepted() == 101; }, 10s);
    ASSERT_TRUE(again) << describe(status.last());
    const auto* imu01 = sensor(*again, "imu-01");
    EXPECT_EQ(imu01->gap_resets(), 1u);
    EXPECT_EQ(imu01->rejected_stamp_order(), 0u);
    EXPECT_EQ(imu01->clock_resets(), 0u);
    stream(imu, "imu-01", 101, back + kStep, 20);
    const auto fresh = status.await(
        [](const auto& s) { return sensor(s, "imu-01")->accepted() == 121 && !sensor(s, "imu-01")->stale(); },
        10s);
    EXPECT_TRUE(fresh) << describe(status.last());
  }
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
  EXPECT_NE(daemon->output().find("sensor 'imu-01': back after a silence"), std::string::npos)
      << daemon->output();
  expect_no_shm_leftovers(shm_before, domain);
}

// mocap-replay killed with SIGKILL mid-stream: mocapd keeps serving, the sensor goes stale, and a new
// replay of the same trial (its clock starts again, behind the last stamp) is followed again after
// kResyncRun samples (a clock reset, not a lock-out).
TEST(ProcessFaults, KilledReplayLeavesTheDaemonServing) {
  MOCAP_REQUIRE(broad_missing("02_undisturbed_slow_rotation_B.csv"));
  ScratchDir dir;
  const int domain = reliability_domain(12);
  const ShmLeftoversRemoval killed_replays_files(domain);  // a killed replay cannot remove them
  const std::string config_path = write_config(dir.path());
  const auto config = server::load_config(config_path);
  auto daemon = start_mocapd(dir.path(), config_path, domain, dir.path() / "calibration.yaml");
  const auto trial = broad_dir() / "02_undisturbed_slow_rotation_B.csv";
  const std::vector<std::string> replay_argv{
      MOCAP_REPLAY_EXE, "--config", config_path, "--domain", std::to_string(domain),
      "--speed",        "realtime", "--sensor",  "imu-01",   trial.string()};
  {
    dds::Participant participant(domain, config.transport, "reliability-test");
    StatusProbe status(participant, config);
    ChildProcess replay(replay_argv, dir.path() / "replay-1.log");
    ASSERT_TRUE(status.await([](const auto& s) { return sensor(s, "imu-01")->accepted() >= 200; }, 20s))
        << describe(status.last()) << replay.output();
    replay.signal(SIGKILL);
    ASSERT_EQ(replay.wait(5s), -SIGKILL);
    const auto stale = status.await([](const auto& s) { return sensor(s, "imu-01")->stale(); }, 10s);
    ASSERT_TRUE(stale) << describe(status.last());
    const std::uint64_t accepted = sensor(*stale, "imu-01")->accepted();
    ASSERT_TRUE(daemon->running()) << daemon->output();

    ChildProcess again(replay_argv, dir.path() / "replay-2.log");
    const auto followed = status.await(
        [&](const auto& s) {
          return sensor(s, "imu-01")->accepted() >= accepted + 200 && !sensor(s, "imu-01")->stale();
        },
        20s);
    ASSERT_TRUE(followed) << describe(status.last()) << again.output();
    const auto* imu01 = sensor(*followed, "imu-01");
    EXPECT_EQ(imu01->clock_resets(), 1u);
    EXPECT_EQ(imu01->rejected_stamp_order(), 4u);
    again.signal(SIGTERM);
    EXPECT_EQ(again.wait(15s), 0) << again.output();
  }
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
}

// Clients killed with SIGKILL leave reliable readers that never answer until their leases run out: a
// recorder on the skeleton and a viewer on the status. mocapd's stop waits for acknowledgements 2 s at
// most in all (docs/daemon.md), not 2 s per writer that such a reader matches (4 s here before).
TEST(ProcessFaults, StopWaitsForReadersThatNeverAnswerOnceForEveryWriter) {
  ScratchDir dir;
  const int domain = reliability_domain(13);
  const ShmLeftoversRemoval killed_clients_files(domain);  // killed clients cannot remove them
  const std::string config_path = write_config(dir.path());
  const auto config = server::load_config(config_path);
  auto daemon = start_mocapd(dir.path(), config_path, domain, dir.path() / "calibration.yaml");
  {
    dds::Participant participant(domain, config.transport, "reliability-test");
    StatusProbe status(participant, config);
    ChildProcess recorder({MOCAP_RECORD_EXE, "--config", config_path, "--domain", std::to_string(domain),
                           "--follow", "--dir", (dir.path() / "takes").string()},
                          dir.path() / "record.log");
    ChildProcess viewer(
        {MOCAP_ECHO_EXE, "--config", config_path, "--domain", std::to_string(domain), "--topic", "status"},
        dir.path() / "echo.log");
    ASSERT_TRUE(status.await([](const auto& s) { return s.skeleton_readers() == 1; }, 20s))
        << describe(status.last()) << recorder.output();
    ASSERT_TRUE(wait_for_output(viewer, "status " + kServer + " ")) << viewer.output();
    for (ChildProcess* client : {&recorder, &viewer}) {
      client->signal(SIGKILL);
      ASSERT_EQ(client->wait(5s), -SIGKILL);
    }
  }
  const auto stopping = Clock::now();
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
  const double stop_s = std::chrono::duration<double>(Clock::now() - stopping).count();
  std::printf("stop with two killed clients' readers matched: %.2f s\n", stop_s);
  EXPECT_LT(stop_s, 3.5) << "a stop waits 2 s for acknowledgements in all, then ends" << daemon->output();
}

}  // namespace
}  // namespace mocap::test
