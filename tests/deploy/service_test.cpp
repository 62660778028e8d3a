// SPDX-License-Identifier: MIT
// mocapd as a systemd service: the unit file passes `systemd-analyze verify`, and mocapd speaks the notify
// protocol to a NOTIFY_SOCKET this test reads (no systemd needed): READY=1 once it serves, WATCHDOG=1 at
// half of WATCHDOG_USEC, STOPPING=1 on SIGTERM.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>

#include "dds_test_support.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {
namespace {

using Clock = std::chrono::steady_clock;

/// A datagram socket standing in for systemd's notify socket.
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.string().copy(address.sun_path, sizeof(address.sun_path) - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0) << path;
  }
  ~NotifySocket() { close(fd_); }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  struct Message {
    Clock::time_point at;
    std::string text;
  };
  /// The next datagram, or nullopt after `timeout`.
  std::optional<Message> receive(std::chrono::milliseconds timeout) {
    pollfd readable{fd_, POLLIN, 0};
    if (poll(&readable, 1, static_cast<int>(timeout.count())) != 1) return std::nullopt;
    char buffer[4096];
    const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0) return std::nullopt;
    return Message{Clock::now(), std::string(buffer, static_cast<std::size_t>(n))};
  }
  /// Datagrams until one contains `field` (e.g. "READY=1"); that one, or nullopt after `timeout`.
  std::optional<Message> await(const std::string& field, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      auto message = receive(left);
      if (message && message->text.find(field) != std::string::npos) return message;
    }
    return std::nullopt;
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// Starts mocapd with NOTIFY_SOCKET and WATCHDOG_USEC in its environment only.
std::unique_ptr<ChildProcess> start_notifying_mocapd(const ScratchDir& dir, const NotifySocket& socket,
                                                     std::chrono::microseconds watchdog, int domain) {
  setenv("NOTIFY_SOCKET", socket.path().c_str(), 1);
  setenv("WATCHDOG_USEC", std::to_string(watchdog.count()).c_str(), 1);
  unsetenv("WATCHDOG_PID");  // as systemd sets it: for the service's main process, which mocapd is
  auto daemon = std::make_unique<ChildProcess>(
      std::vector<std::string>{MOCAPD_EXE, "--config", kReplayConfig, "--domain", std::to_string(domain),
                               "--calibration-file", (dir.path() / "calibration.yaml").string()},
      dir.path() / "mocapd.log");
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  return daemon;
}

TEST(ServiceNotify, ReadyWatchdogAndStopping) {
  ScratchDir dir;
  NotifySocket socket(dir.path() / "notify.sock");
  const int domain = kServiceDomains.at(0);
  const auto before = fastdds_shm_files();
  const auto watchdog = std::chrono::milliseconds(1000);
  auto daemon = start_notifying_mocapd(dir, socket, watchdog, domain);

  const auto ready = socket.await("READY=1", std::chrono::seconds(20));
  ASSERT_TRUE(ready.has_value()) << daemon->output();
  EXPECT_NE(ready->text.find("STATUS=running: 2 segments on domain " + std::to_string(domain)),
            std::string::npos)
      << ready->text;
  // Ready means serving: a status request answered at once, by a daemon whose writers and readers exist.
  ChildProcess status({MOCAP_COMMAND_EXE, "--config", kReplayConfig, "--domain", std::to_string(domain),
                       "--timeout", "5", "status"},
                      dir.path() / "status.log");
  EXPECT_EQ(status.wait(std::chrono::seconds(10)), 0) << status.output();

  // Keep-alives every 500 ms (half of 1 s), none late enough for systemd to kill the service.
  std::vector<Clock::time_point> keep_alives;
  const auto listen_until = Clock::now() + std::chrono::seconds(4);
  while (Clock::now() < listen_until) {
    if (const auto m = socket.receive(std::chrono::milliseconds(100)); m && m->text == "WATCHDOG=1")
      keep_alives.push_back(m->at);
  }
  ASSERT_GE(keep_alives.size(), 5u) << "WATCHDOG=1 every 500 ms expected over 4 s";
  std::vector<double> gaps_ms;
  for (std::size_t i = 1; i < keep_alives.size(); ++i)
    gaps_ms.push_back(std::chrono::duration<double, std::milli>(keep_alives[i] - keep_alives[i - 1]).count());
  std::sort(gaps_ms.begin(), gaps_ms.end());
  const double median_ms = gaps_ms[gaps_ms.size() / 2];
  EXPECT_GT(median_ms, 400.0);
  EXPECT_LT(median_ms, 650.0);
  EXPECT_LT(gaps_ms.back(), 1000.0) << "a keep-alive came later than WATCHDOG_USEC";
  std::printf("notify: READY=1, WATCHDOG=1 every %.0f ms (median; max %.0f ms) for WATCHDOG_USEC=1 s\n",
              median_ms, gaps_ms.back());

  daemon->signal(SIGTERM);
  const auto stopping = socket.await("STOPPING=1", std::chrono::seconds(5));
  EXPECT_TRUE(stopping.has_value());
  EXPECT_EQ(daemon->wait(std::chrono::seconds(15)), 0) << daemon->output();
  expect_no_shm_leftovers(before, domain);
}

// The unit as cmake --install puts it, checked as systemd would load it, and its hardening scored.
TEST(ServiceUnit, VerifiesWithSystemdAnalyze) {
  ScratchDir dir;
  const std::filesystem::path analyze = "/usr/bin/systemd-analyze";
  MOCAP_REQUIRE(std::filesystem::exists(analyze)
                    ? std::nullopt
                    : std::optional<std::string>("systemd-analyze not installed"));
  // The unit as installed, but with ExecStart at the mocapd just built: verify checks that it exists.
  std::ifstream in(std::string(MOCAP_SOURCE_DIR) + "/config/systemd/mocapd.service");
  const auto unit = dir.path() / "mocapd.service";
  std::ofstream out(unit);
  std::string line;
  bool exec_start = false;
  while (std::getline(in, line)) {
    if (line.starts_with("ExecStart=/usr/local/bin/mocapd ")) {
      line = "ExecStart=" + std::string(MOCAPD_EXE) +
             line.substr(std::string("ExecStart=/usr/local/bin/mocapd").size());
      exec_start = true;
    }
    out << line << '\n';
  }
  out.close();
  ASSERT_TRUE(exec_start) << "no ExecStart=/usr/local/bin/mocapd line";

  // verify exits 0 even for unknown keys, which it only prints: no output at all is the pass.
  ChildProcess verify({analyze.string(), "verify", unit.string()}, dir.path() / "verify.log");
  EXPECT_EQ(verify.wait(std::chrono::seconds(30)), 0) << verify.output();
  EXPECT_EQ(verify.output(), "");

  ChildProcess security({analyze.string(), "security", "--offline=true", "--no-pager", unit.string()},
                        dir.path() / "security.log");
  EXPECT_EQ(security.wait(std::chrono::seconds(30)), 0) << security.output();
  std::smatch level;
  const std::string report = security.output();
  ASSERT_TRUE(
      std::regex_search(report, level, std::regex(R"(Overall exposure level for \S+: ([0-9.]+) (\S+))")))
      << report;
  std::printf("unit: systemd-analyze security exposure %s (%s)\n", level[1].str().c_str(),
              level[2].str().c_str());
  EXPECT_LT(std::stod(level[1]), 2.0) << "the hardening got weaker";
}

}  // namespace
}  // namespace mocap::test
