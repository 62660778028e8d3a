// SPDX-License-Identifier: MIT
// The multi-host layout of docs/deployment.md on three network namespaces (NetworkLab): sensors on one
// host, mocapd on another, the viewer and recorder on a third, over UDP with interface whitelists and
// unicast peers, and through a Fast DDS discovery server on the daemon's host.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>

#include "dds_test_support.hpp"
#include "mocap_test_domains.hpp"
#include "network_lab.hpp"

namespace mocap::test {
namespace {

const int kDomain = kLabDomains.at(0);  // in the lab's namespaces: no other test can see it
/// The reference chain of test `index` (0, 1) on the machine's own shared memory.
int one_host_domain(int index) { return kOneHostDomains.at(index); }

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The `dds:` lines of `host` over UDP: its own address whitelisted, the two others as unicast peers.
std::string udp_lines(Host host) {
  std::string peers;
  for (const Host other : {Host::kSensor, Host::kDaemon, Host::kViewer})
    if (other != host) peers += (peers.empty() ? "" : ", ") + NetworkLab::address(other);
  return "  transport: udp\n  udp: { interfaces: [" + NetworkLab::address(host) + "], initial_peers: [" +
         peers + "] }";
}

/// The `dds:` lines of `host` with the discovery server on the daemon's host. There the server rewrites
/// its clients' locators to 127.0.0.1, so the daemon's whitelist needs loopback too (toolchain.md §8.18).
std::string discovery_server_lines(Host host) {
  const std::string interfaces =
      host == Host::kDaemon ? NetworkLab::address(host) + ", 127.0.0.1" : NetworkLab::address(host);
  return "  transport: discovery_server\n  udp: { interfaces: [" + interfaces +
         "] }\n  discovery_server: { address: " + NetworkLab::address(Host::kDaemon) + " }";
}

/// One sensor's line of a `mocap-echo --topic status` block.
struct SensorStatus {
  std::uint64_t accepted = 0;
  std::uint64_t seq_gaps = 0;
  double rate_hz = 0.0;
  bool stale = true;
};

/// The last complete `mocap-echo --topic status` block in `log` (a status line followed by one line per
/// sensor), by sensor id; empty before the first one.
std::map<std::string, SensorStatus> last_status(const std::string& log, std::size_t sensors) {
  static const std::regex kSensorLine(
      R"(^  (\S+) \(\S+\) accepted=(\d+) .* seq_gaps=(\d+) .* rate=([0-9.]+) Hz stale=([01]) )");
  std::istringstream in(log);
  std::string line;
  std::map<std::string, SensorStatus> block;
  std::map<std::string, SensorStatus> last;
  while (std::getline(in, line)) {
    if (line.starts_with("status ")) {
      block.clear();
      continue;
    }
    std::smatch m;
    if (!std::regex_search(line, m, kSensorLine)) continue;
    block[m[1]] = {std::stoull(m[2]), std::stoull(m[3]), std::stod(m[4]), m[5] == "1"};
    if (block.size() == sensors && !in.eof()) last = block;  // complete, its last line not cut short
  }
  return last;
}

std::uint64_t total(const std::map<std::string, SensorStatus>& status, std::uint64_t SensorStatus::*field) {
  std::uint64_t sum = 0;
  for (const auto& [id, s] : status) sum += s.*field;
  return sum;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    MOCAP_REQUIRE(NetworkLab::unavailable());
    MOCAP_REQUIRE(broad_missing("02_undisturbed_slow_rotation_B.csv"));
    lab_.emplace(dir_.path());
  }

  /// `source` for `host`, with its `dds:` transport lines replaced by `lines(host)`.
  std::string config_for(Host host, const std::string& source,
                         const std::function<std::string(Host)>& lines) {
    return config_with(source, lines(host), dir_.path() / (NetworkLab::name(host) + ".yaml"));
  }

  ChildProcess& start(Host host, const std::string& what, std::vector<std::string> argv) {
    processes_.push_back(
        std::make_unique<ChildProcess>(lab_->on(host, std::move(argv)), dir_.path() / (what + ".log")));
    return *processes_.back();
  }

  ChildProcess& start_daemon(const std::string& config) {
    return start(Host::kDaemon, "daemon-mocapd",
                 {MOCAPD_EXE, "--config", config, "--domain", std::to_string(kDomain), "--log-level", "info",
                  "--calibration-file", (dir_.path() / "calibration.yaml").string()});
  }

  /// The BROAD trial from the sensor host through mocapd to a recorder on the viewer host, reliable
  /// (config/broad_replay.yaml): byte for byte what the same chain records on one host over shared memory,
  /// so the network changed nothing; and equal to the offline filter (mocap-eval).
  void expect_broad_trial_bit_identical(const std::function<std::string(Host)>& lines, int index) {
    const auto trial = broad_dir() / "02_undisturbed_slow_rotation_B.csv";
    const std::size_t rows = clients::read_trial_csv(trial).rows.size();
    const std::string domain = std::to_string(kDomain);
    auto& daemon = start_daemon(config_for(Host::kDaemon, kReplayConfig, lines));
    const auto ready = dir_.path() / "viewer-record.ready";
    const auto recorded = dir_.path() / "viewer-imu.csv";
    auto& record = start(Host::kViewer, "viewer-record",
                         {MOCAP_RECORD_EXE, "--config", config_for(Host::kViewer, kReplayConfig, lines),
                          "--domain", domain, "--segment", "imu", "--out", recorded.string(), "--count",
                          std::to_string(rows), "--timeout", "60", "--ready-file", ready.string()});
    ASSERT_TRUE(wait_for_file(ready, std::chrono::seconds(20))) << "mocap-record never matched";
    // As in Chain::start_record: the recorder has matched mocapd's writer, which may match the recorder a
    // little later; mocapd logs its side.
    const auto matched = std::string(dds::kSegmentTopic) + ": 1 matched readers";
    ASSERT_TRUE(wait_for_output(daemon, matched, std::chrono::seconds(20))) << daemon.output();
    const auto replay_start = Clock::now();
    auto& replay =
        start(Host::kSensor, "sensor-replay",
              {MOCAP_REPLAY_EXE, "--config", config_for(Host::kSensor, kReplayConfig, lines), "--domain",
               domain, "--speed", "max", "--timeout", "20", "--sensor", "broad", trial.string()});
    ASSERT_EQ(replay.wait(std::chrono::seconds(60)), 0) << replay.output();
    const double replay_s = seconds_since(replay_start);
    ASSERT_EQ(record.wait(std::chrono::seconds(60)), 0) << record.output();
    daemon.signal(SIGTERM);
    EXPECT_EQ(daemon.wait(std::chrono::seconds(15)), 0) << daemon.output();

    const auto shm_before = fastdds_shm_files();
    Chain one_host(dir_, one_host_domain(index));
    one_host.start_daemon();
    auto& one_host_record = one_host.start_record("imu", rows);
    ASSERT_EQ(one_host.replay({{"broad", trial}}), 0);
    ASSERT_EQ(one_host_record.wait(std::chrono::seconds(60)), 0) << one_host_record.output();
    one_host.stop_daemon();
    expect_no_shm_leftovers(shm_before, one_host_domain(index));
    EXPECT_EQ(file_text(recorded), file_text(one_host.recorded("imu")))
        << "the network changed the estimates";

    const double worst = expect_same_orientations(recorded, evaluate_offline(trial, dir_.path()), 1e-9);
    std::printf(
        "multi-host: %zu samples sensor host -> daemon host -> viewer host in %.2f s (%.0f samples/s); "
        "recorded byte for byte as on one host over SHM; worst difference to mocap-eval %.3g\n",
        rows, replay_s, static_cast<double>(rows) / replay_s, worst);
  }

  /// Live sensors (mocap-sim's 17 IMUs at 100 Hz, best effort: config/full_body.yaml) on the sensor host,
  /// mocapd on the daemon host and `mocap-echo --topic status` on the viewer host, over UDP.
  void start_live() {
    const auto full_body = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";
    const std::string domain = std::to_string(kDomain);
    daemon_ = &start_daemon(config_for(Host::kDaemon, full_body, udp_lines));
    start(Host::kSensor, "sensor-sim",
          {MOCAP_SIM_EXE, "--config", config_for(Host::kSensor, full_body, udp_lines), "--domain", domain,
           "--timeout", "20"});
    status_ = &start(Host::kViewer, "viewer-status",
                     {MOCAP_ECHO_EXE, "--config", config_for(Host::kViewer, full_body, udp_lines), "--domain",
                      domain, "--topic", "status", "--timeout", "120"});
  }

  /// Waits for a status block for which `done` holds; returns it (empty on timeout, after a failure).
  std::map<std::string, SensorStatus> await_status(
      const std::string& what, const std::function<bool(const std::map<std::string, SensorStatus>&)>& done,
      std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      if (auto status = last_status(status_->output(), kLiveSensors); !status.empty() && done(status))
        return status;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << what << ": not within " << timeout.count() << " s; last status:\n" << status_->output();
    return {};
  }
  /// Every sensor fresh and at ≥ 90 % of mocap-sim's 100 Hz.
  static bool all_live(const std::map<std::string, SensorStatus>& status) {
    for (const auto& [id, s] : status)
      if (s.stale || s.rate_hz < 90.0) return false;
    return true;
  }

  static constexpr std::size_t kLiveSensors = 17;
  ScratchDir dir_;
  std::optional<NetworkLab> lab_;
  std::vector<std::unique_ptr<ChildProcess>> processes_;  // stopped before the lab goes
  ChildProcess* daemon_ = nullptr;
  ChildProcess* status_ = nullptr;
};

TEST_F(MultiHost, BroadTrialOverUdpIsBitIdentical) { expect_broad_trial_bit_identical(udp_lines, 0); }

TEST_F(MultiHost, BroadTrialThroughDiscoveryServerIsBitIdentical) {
  start(Host::kDaemon, "daemon-discovery-server",
        {FAST_DISCOVERY_SERVER_EXE, "-i", "0", "-l", NetworkLab::address(Host::kDaemon), "-p", "11811"});
  expect_broad_trial_bit_identical(discovery_server_lines, 1);
}

// 5 % of the sensor host's packets to the daemon dropped: best-effort samples are lost, mocapd counts each
// missing sequence number and keeps running.
TEST_F(MultiHost, LossOnTheSensorLinkIsCountedAsSequenceGaps) {
  start_live();
  const auto before = await_status("all 17 sensors live", all_live, std::chrono::seconds(20));
  ASSERT_FALSE(before.empty());
  lab_->set_loss(Host::kSensor, Host::kDaemon, 0.05);
  const std::uint64_t accepted_before = total(before, &SensorStatus::accepted);
  const std::uint64_t gaps_before = total(before, &SensorStatus::seq_gaps);
  // 5 s of samples (17 × 100 Hz) under loss.
  const auto during = await_status(
      "5 s of samples under loss",
      [&](const auto& s) { return total(s, &SensorStatus::accepted) >= accepted_before + 17 * 100 * 5; },
      std::chrono::seconds(20));
  ASSERT_FALSE(during.empty());
  lab_->set_loss(Host::kSensor, Host::kDaemon, 0.0);
  const std::uint64_t accepted = total(during, &SensorStatus::accepted) - accepted_before;
  const std::uint64_t gaps = total(during, &SensorStatus::seq_gaps) - gaps_before;
  const double lost = static_cast<double>(gaps) / static_cast<double>(accepted + gaps);
  std::printf(
      "multi-host: 5 %% loss on the sensor link: %llu samples accepted, %llu counted as sequence gaps "
      "(%.1f %%)\n",
      static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(gaps), 100.0 * lost);
  EXPECT_GT(lost, 0.02) << "the dropped samples were not counted";
  EXPECT_LT(lost, 0.10);
  EXPECT_TRUE(daemon_->running()) << daemon_->output();
  await_status("live again without loss", all_live, std::chrono::seconds(10));
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(std::chrono::seconds(15)), 0) << daemon_->output();
}

// The sensor host's cable pulled for 2 s: every segment goes stale, and all recover once it is back.
TEST_F(MultiHost, LinkCutMakesSegmentsStaleAndTheyRecover) {
  start_live();
  ASSERT_FALSE(await_status("all 17 sensors live", all_live, std::chrono::seconds(20)).empty());
  const auto cut = Clock::now();
  lab_->set_link(Host::kSensor, false);
  const auto all_stale = [](const auto& status) {
    for (const auto& [id, s] : status)
      if (!s.stale) return false;
    return true;
  };
  ASSERT_FALSE(await_status("every segment stale", all_stale, std::chrono::seconds(5)).empty());
  const double stale_s = seconds_since(cut);
  EXPECT_LT(stale_s, 2.0) << "stale only after the cable was back";
  std::this_thread::sleep_until(cut + std::chrono::seconds(2));  // the cut itself lasts 2 s
  lab_->set_link(Host::kSensor, true);
  const auto plugged = Clock::now();
  ASSERT_FALSE(await_status("all live again", all_live, std::chrono::seconds(15)).empty());
  const double recover_s = seconds_since(plugged);
  std::printf(
      "multi-host: 2 s link cut: every segment stale %.2f s after the cut, all live again (>= 90 Hz) "
      "%.2f s after the link came back (status every 1 s)\n",
      stale_s, recover_s);
  EXPECT_TRUE(daemon_->running()) << daemon_->output();
  daemon_->signal(SIGTERM);
  EXPECT_EQ(daemon_->wait(std::chrono::seconds(15)), 0) << daemon_->output();
}

}  // namespace
}  // namespace mocap::test
