// SPDX-License-Identifier: MIT
// Hosts on one switch, made of network namespaces: nothing is added to the machine's own namespace, and
// every packet stays inside the namespaces the lab made (or on their loopbacks).
#pragma once

#include <signal.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "child_process.hpp"

namespace mocap::test {

enum class Host { kSensor, kDaemon, kViewer, kStandby, kDaemonTap, kStandbyTap };

/// Hosts `sensor` 192.0.2.1, `daemon` 192.0.2.2, `viewer` 192.0.2.3 and, for the hot-standby test,
/// `standby` 192.0.2.4 and a monitor of each daemon, `daemon-tap` .5 and `standby-tap` .6 (TEST-NET-1, routed
/// nowhere), each a namespace with `lo` up and `eth0`, a veth whose
/// other end is a port of the bridge `br0` in one more namespace, the switch. The destructor deletes the
/// namespaces, and with them every veth, the bridge and every iptables rule inside them; the constructor
/// first deletes what a killed earlier run left.
class NetworkLab {
 public:
  /// Why no lab can be made here (not root, no `ip`), or nullopt.
  static std::optional<std::string> unavailable() {
    if (geteuid() != 0) return "network namespaces need root";
    if (!std::filesystem::exists(kIp)) return std::string(kIp) + " not found (iproute2)";
    if (!std::filesystem::exists(kIptables)) return std::string(kIptables) + " not found (iptables)";
    return std::nullopt;
  }

  /// Builds the lab of `hosts`; commands' output goes to files in `log_dir`. Throws naming the command that
  /// failed.
  explicit NetworkLab(std::filesystem::path log_dir,
                      std::vector<Host> hosts = {Host::kSensor, Host::kDaemon, Host::kViewer})
      : log_dir_(std::move(log_dir)),
        prefix_("mocaplab" + std::to_string(getpid()) + "-"),
        hosts_(std::move(hosts)) {
    remove_leftovers();
    try {
      ip({"netns", "add", switch_ns()});
      ip({"-n", switch_ns(), "link", "add", "br0", "type", "bridge"});
      ip({"-n", switch_ns(), "link", "set", "br0", "up"});
      for (const Host host : hosts_) {
        const std::string ns = netns(host);
        ip({"netns", "add", ns});
        ip({"link", "add", "eth0", "netns", ns, "type", "veth", "peer", "name", port(host), "netns",
            switch_ns()});
        ip({"-n", switch_ns(), "link", "set", port(host), "master", "br0", "up"});
        ip({"-n", ns, "link", "set", "lo", "up"});
        ip({"-n", ns, "addr", "add", address(host) + "/24", "dev", "eth0"});
        ip({"-n", ns, "link", "set", "eth0", "up"});
      }
    } catch (...) {
      remove();
      throw;
    }
  }
  ~NetworkLab() { remove(); }
  NetworkLab(const NetworkLab&) = delete;
  NetworkLab& operator=(const NetworkLab&) = delete;

  [[nodiscard]] static std::string address(Host host) {
    return "192.0.2." + std::to_string(static_cast<int>(host) + 1);
  }
  [[nodiscard]] static std::string name(Host host) {
    constexpr std::array<const char*, 6> kNames{"sensor",  "daemon",     "viewer",
                                                "standby", "daemon-tap", "standby-tap"};
    return kNames[static_cast<std::size_t>(host)];
  }
  /// `argv` run on `host`: prefixed with `ip netns exec`, which execs it, so signals reach the program.
  [[nodiscard]] std::vector<std::string> on(Host host, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {kIp, "netns", "exec", netns(host)});
    return argv;
  }

  /// Pulls (false) or plugs back (true) `host`'s cable at the switch.
  void set_link(Host host, bool up) const {
    ip({"-n", switch_ns(), "link", "set", port(host), up ? "up" : "down"});
  }
  /// Drops that fraction of the packets `to` receives from `from`, at random (iptables `statistic`: this
  /// kernel has no tc netem); 0 removes the rule.
  void set_loss(Host from, Host to, double probability) {
    if (!loss_rule_.empty()) iptables(loss_host_, "-D", loss_rule_);
    loss_rule_.clear();
    if (probability <= 0.0) return;
    loss_rule_ = {"INPUT",
                  "-i",
                  "eth0",
                  "-s",
                  address(from),
                  "-m",
                  "statistic",
                  "--mode",
                  "random",
                  "--probability",
                  std::to_string(probability),
                  "-j",
                  "DROP"};
    loss_host_ = to;
    iptables(to, "-A", loss_rule_);
  }

 private:
  static constexpr const char* kIp = "/usr/sbin/ip";
  static constexpr const char* kIptables = "/usr/sbin/iptables";

  [[nodiscard]] std::string netns(Host host) const { return prefix_ + name(host); }
  [[nodiscard]] std::string switch_ns() const { return prefix_ + "switch"; }
  [[nodiscard]] static std::string port(Host host) { return "p-" + name(host); }

  void ip(std::vector<std::string> args) const {
    args.insert(args.begin(), kIp);
    run(args);
  }
  void iptables(Host host, const std::string& verb, const std::vector<std::string>& rule) const {
    std::vector<std::string> argv{kIp, "netns", "exec", netns(host), kIptables, verb};
    argv.insert(argv.end(), rule.begin(), rule.end());
    run(argv);
  }
  void run(const std::vector<std::string>& argv) const {
    ChildProcess command(argv, log_dir_ / "network-lab.command.log");
    const auto rc = command.wait(std::chrono::seconds(10));
    if (rc != 0) {
      std::string text;
      for (const auto& a : argv) text += a + " ";
      throw std::runtime_error(text + "failed: " + command.output());
    }
  }

  void remove() const {
    for (const Host host : hosts_) delete_netns(netns(host));
    delete_netns(switch_ns());
  }
  void delete_netns(const std::string& ns) const {
    if (!std::filesystem::exists("/run/netns/" + ns)) return;
    ChildProcess command({kIp, "netns", "del", ns}, log_dir_ / "network-lab.remove.log");
    command.wait(std::chrono::seconds(10));
  }
  /// The test process of a lab's namespace "mocaplab<pid>-<host>", or nullopt for any other name. Parsed
  /// by hand: GCC 12's <regex> fails -Wmaybe-uninitialized under -O1 with ASan (GCC bug 105562).
  static std::optional<pid_t> lab_owner(std::string_view ns) {
    constexpr std::string_view kPrefix = "mocaplab";
    if (!ns.starts_with(kPrefix)) return std::nullopt;
    ns.remove_prefix(kPrefix.size());
    const auto dash = ns.find('-');
    if (dash == 0 || dash == std::string_view::npos || dash > 9 || dash + 1 == ns.size()) return std::nullopt;
    pid_t pid = 0;
    for (const char c : ns.substr(0, dash)) {
      if (c < '0' || c > '9') return std::nullopt;
      pid = pid * 10 + (c - '0');
    }
    for (const char c : ns.substr(dash + 1)) {
      if (c < 'a' || c > 'z') return std::nullopt;
    }
    return pid;
  }
  /// Namespaces of labs whose test process is gone (killed by a ctest timeout, say).
  void remove_leftovers() const {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/run/netns", ec)) {
      const std::string ns = entry.path().filename().string();
      const auto owner = lab_owner(ns);
      if (owner && kill(*owner, 0) != 0) delete_netns(ns);
    }
  }

  std::filesystem::path log_dir_;
  std::string prefix_;
  std::vector<Host> hosts_;
  std::vector<std::string> loss_rule_;  ///< the iptables rule set_loss added, empty if none
  Host loss_host_ = Host::kDaemon;
};

}  // namespace mocap::test
