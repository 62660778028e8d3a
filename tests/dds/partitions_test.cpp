// SPDX-License-Identifier: MIT
// dds.partition / --partition: two studios on one network (here one domain over shared memory), each with a
// mocapd and a mocap-sim actor whose sensors have the same ids; each daemon takes only its studio's samples,
// and a viewer in one studio sees only that studio's daemon. And a second daemon of one studio refuses to
// start.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <map>

#include "ServerStatusPubSubTypes.h"
#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/wire/wire.hpp"

namespace mocap::test {
namespace {

/// The statuses a viewer in one partition receives, by server name.
class StudioStatuses {
 public:
  StudioStatuses(int domain, const std::string& partition)
      : participant_(domain, transport(partition), "probe") {
    reader_ = participant_.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic,
                                                                      server::ServerConfig{}.topics.status);
  }
  /// Takes what arrived; the newest status of each server.
  const std::map<std::string, mocap::ServerStatus>& poll() {
    dds::take_available<mocap::ServerStatus>(*reader_, [&](const mocap::ServerStatus& s, const auto&) {
      latest_[std::string(server::view(s.server()))] = s;
    });
    return latest_;
  }

 private:
  static dds::TransportSpec transport(const std::string& partition) {
    dds::TransportSpec t;
    t.partition = partition;
    return t;
  }
  dds::Participant participant_;
  eprosima::fastdds::dds::DataReader* reader_;
  std::map<std::string, mocap::ServerStatus> latest_;
};

/// Every sensor of `status` accepted at `rate_hz` ± 15 %, none refused for its stamps.
bool at_rate(const mocap::ServerStatus& status, double rate_hz) {
  if (status.sensors().size() != 17) return false;
  for (const auto& s : status.sensors()) {
    if (s.rate_hz() < 0.85 * rate_hz || s.rate_hz() > 1.15 * rate_hz || s.rejected_stamp_order() != 0)
      return false;
  }
  return true;
}

TEST(Partitions, DaemonsOnOneNetworkTakeOnlyTheirStudiosSensors) {
  ScratchDir dir;
  const int domain = test_domain(7);
  const auto shm_before = fastdds_shm_files();
  {
    const std::string config = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";
    std::vector<std::unique_ptr<ChildProcess>> processes;
    // The studios' actors differ in rate, so a daemon fed both would count the sum (and refuse stamps).
    const std::map<std::string, int> rates{{"studio-a", 100}, {"studio-b", 40}};
    for (const auto& studio_rate : rates) {
      const std::string& studio = studio_rate.first;  // named: a lambda below captures it
      const int rate = studio_rate.second;
      // Each daemon its own server name, so a viewer can tell whose status it got.
      const std::string daemon_config =
          rewrite_config(config, dir.path() / (studio + ".yaml"), [&](std::string& line) {
            if (line.starts_with("server: ")) line = "server: { name: mocapd-" + studio + " }";
          });
      processes.push_back(std::make_unique<ChildProcess>(
          std::vector<std::string>{MOCAPD_EXE, "--config", daemon_config, "--domain", std::to_string(domain),
                                   "--partition", studio, "--calibration-file",
                                   (dir.path() / (studio + ".calibration.yaml")).string()},
          dir.path() / ("mocapd-" + studio + ".log")));
      processes.push_back(std::make_unique<ChildProcess>(
          std::vector<std::string>{MOCAP_SIM_EXE, "--config", config, "--domain", std::to_string(domain),
                                   "--partition", studio, "--rate", std::to_string(rate), "--timeout", "20"},
          dir.path() / ("sim-" + studio + ".log")));
    }
    StudioStatuses probe_a(domain, "studio-a");
    StudioStatuses probe_b(domain, "studio-b");
    StudioStatuses probe_default(domain, "");
    bool a_ok = false;
    bool b_ok = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!(a_ok && b_ok) && std::chrono::steady_clock::now() < deadline) {
      const auto& a = probe_a.poll();
      const auto& b = probe_b.poll();
      a_ok = a.contains("mocapd-studio-a") && at_rate(a.at("mocapd-studio-a"), 100.0);
      b_ok = b.contains("mocapd-studio-b") && at_rate(b.at("mocapd-studio-b"), 40.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (const auto& [studio, probe] : {std::pair{"studio-a", &probe_a}, std::pair{"studio-b", &probe_b}}) {
      const auto& seen = probe->poll();
      ASSERT_EQ(seen.size(), 1u) << studio << ": a viewer sees its studio's daemon only";
      ASSERT_TRUE(seen.contains(std::string("mocapd-") + studio));
      const auto& status = seen.begin()->second;
      double low = 1e9;
      double high = 0.0;
      std::uint64_t refused = 0;
      for (const auto& s : status.sensors()) {
        low = std::min(low, s.rate_hz());
        high = std::max(high, s.rate_hz());
        refused += s.rejected_stamp_order();
      }
      std::printf("partitions: %s: %zu sensors at %.1f-%.1f Hz, %llu samples refused for their stamps\n",
                  studio, status.sensors().size(), low, high, static_cast<unsigned long long>(refused));
      EXPECT_EQ(status.unknown_sensor_samples(), 0u);
    }
    EXPECT_TRUE(a_ok) << "studio-a's daemon did not take its 100 Hz actor alone";
    EXPECT_TRUE(b_ok) << "studio-b's daemon did not take its 40 Hz actor alone";
    EXPECT_TRUE(probe_default.poll().empty()) << "a viewer outside both studios saw a daemon";
    for (auto& p : processes) p->signal(SIGTERM);
    for (auto& p : processes) EXPECT_EQ(p->wait(std::chrono::seconds(15)), 0) << p->output();
  }
  expect_no_shm_leftovers(shm_before, domain);
}

// The operator's mistake: the same configuration started by hand a second time on the same domain and
// partition (viewers would get two interleaved streams) refuses to start, exit 3, naming the daemon that
// runs; so does another server name with the same actor. A daemon of another studio starts beside it.
TEST(Partitions, ASecondDaemonOfOneStudioRefusesToStart) {
  ScratchDir dir;
  const int domain = test_domain(12);
  const auto shm_before = fastdds_shm_files();
  {
    const std::string config = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";
    const auto mocapd = [&](const std::string& config_path, const std::string& name,
                            std::vector<std::string> extra = {}) {
      std::vector<std::string> argv{MOCAPD_EXE,
                                    "--config",
                                    config_path,
                                    "--domain",
                                    std::to_string(domain),
                                    "--calibration-file",
                                    (dir.path() / (name + ".calibration.yaml")).string()};
      argv.insert(argv.end(), extra.begin(), extra.end());
      return std::make_unique<ChildProcess>(argv, dir.path() / (name + ".log"));
    };
    auto first = mocapd(config, "first");
    ASSERT_TRUE(wait_for_output(*first, "running:")) << first->output();
    std::array<char, 256> host{};
    ASSERT_EQ(gethostname(host.data(), host.size() - 1), 0);
    const std::string running = "another mocapd 'mocapd' (process " + std::to_string(first->pid()) +
                                " on host '" + host.data() + "')";

    auto again = mocapd(config, "again");
    EXPECT_EQ(again->wait(std::chrono::seconds(15)), 3) << again->output();
    EXPECT_NE(again->output().find(running + " already serves 'mocapd' on this domain and partition"),
              std::string::npos)
        << again->output();

    const std::string renamed = rewrite_config(config, dir.path() / "renamed.yaml", [](std::string& line) {
      if (line.starts_with("server: ")) line = "server: { name: mocapd-2 }";
    });
    auto same_actor = mocapd(renamed, "same-actor");
    EXPECT_EQ(same_actor->wait(std::chrono::seconds(15)), 3) << same_actor->output();
    EXPECT_NE(same_actor->output().find(running + " already publishes actor 'actor1'"), std::string::npos)
        << same_actor->output();

    auto other_studio = mocapd(config, "other-studio", {"--partition", "studio-b"});
    EXPECT_TRUE(wait_for_output(*other_studio, "running:")) << other_studio->output();
    for (auto* daemon : {first.get(), other_studio.get()}) {
      EXPECT_TRUE(daemon->running()) << daemon->output();
      daemon->signal(SIGTERM);
      EXPECT_EQ(daemon->wait(std::chrono::seconds(15)), 0) << daemon->output();
    }
  }
  expect_no_shm_leftovers(shm_before, domain);
}

}  // namespace
}  // namespace mocap::test
