// SPDX-License-Identifier: MIT
// Fast DDS 2.9 hands a participant started after a SIGKILL the dead one's shared-memory ports, whose
// segments it recreates while the processes that kept running still write into the old ones: what they
// send is lost (mocap/dds/crashed_shm_ports.hpp). Our participants hold those ports while they pick
// theirs, so a restarted mocapd takes new ones.
#include "mocap/dds/crashed_shm_ports.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "dds_test_support.hpp"
#include "mocap/dds/participant.hpp"
#include "status_probe.hpp"

namespace mocap::test {
namespace {

using namespace std::chrono_literals;

// Domain 3's unicast ports are 7400 + 750 + 10 = 8160 up to 8399.
TEST(CrashedShmPorts, HoldsTheFreePortsOfTheDomainsUnicastRangeOnly) {
  const ScratchDir dir;
  for (const char* name : {"fastrtps_port8161_el", "fastrtps_port8160_el", "fastrtps_port8399_el",
                           "fastrtps_port8159_el", "fastrtps_port8400_el", "fastrtps_port8162",
                           "fastrtps_port8163_el", "fastrtps_port81x4_el", "sem.fastrtps_port8165_mutex"})
    std::ofstream(dir.path() / name);
  // 8163's participant is alive: its lock is held (flock locks of two descriptors conflict, also in one
  // process).
  const int live = ::open((dir.path() / "fastrtps_port8163_el").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(live, 0);
  ASSERT_EQ(::flock(live, LOCK_EX | LOCK_NB), 0);
  {
    const dds::CrashedShmPorts ports(3, dir.path());
    // 8162's segment has no lock file: one is made for the hold.
    EXPECT_EQ(ports.held(), (std::vector<std::filesystem::path>{
                                dir.path() / "fastrtps_port8160_el", dir.path() / "fastrtps_port8161_el",
                                dir.path() / "fastrtps_port8162_el", dir.path() / "fastrtps_port8399_el"}));
    // What it holds, nobody else can take meanwhile.
    const int other = ::open((dir.path() / "fastrtps_port8160_el").c_str(), O_RDONLY | O_CLOEXEC);
    EXPECT_NE(::flock(other, LOCK_EX | LOCK_NB), 0);
    ::close(other);
  }
  // Released with it, and the lock file made for 8162 removed.
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "fastrtps_port8162_el"));
  EXPECT_EQ(dds::CrashedShmPorts(3, dir.path()).held().size(), 4u);
  ::close(live);
  EXPECT_TRUE(dds::CrashedShmPorts(3, dir.path() / "missing").held().empty());
}

TEST(CrashedShmPorts, MocapdRestartedAfterSigkillTakesNewPorts) {
  const ScratchDir dir;
  const auto config = server::load_config(kReplayConfig);
  const int domain = test_domain(8);
  // The killed mocapd's ports stay until `fastdds shm clean`; this test removes them at its end.
  const ShmLeftoversRemoval killed_daemons_files(domain);
  const auto start_mocapd = [&](const std::string& log) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{MOCAPD_EXE, "--config", kReplayConfig, "--domain", std::to_string(domain),
                                 "--calibration-file", (dir.path() / "calibration.yaml").string()},
        dir.path() / log);
  };
  auto killed = start_mocapd("mocapd-1.log");
  dds::Participant participant(domain, config.transport, "crashed-ports-test");
  StatusProbe status(participant, config);
  ASSERT_TRUE(status.await([](const auto&) { return true; }, 15s)) << killed->output();
  killed->signal(SIGKILL);
  ASSERT_EQ(killed->wait(5s), -SIGKILL);

  std::vector<std::filesystem::path> dead_ports;
  {
    const dds::CrashedShmPorts ports(domain);
    dead_ports = ports.held();
  }
  ASSERT_FALSE(dead_ports.empty()) << "the killed mocapd left no port behind";

  auto restarted = start_mocapd("mocapd-2.log");
  ASSERT_TRUE(wait_for_output(*restarted, "running:", 15s)) << restarted->output();
  // Still free: the restarted mocapd opened none of them.
  EXPECT_EQ(dds::CrashedShmPorts(domain).held(), dead_ports);
  restarted->signal(SIGTERM);
  EXPECT_EQ(restarted->wait(15s), 0) << restarted->output();
}

}  // namespace
}  // namespace mocap::test
