// SPDX-License-Identifier: MIT
// The processes of a recording test: a scratch folder, a DDS domain of the test's family, a configuration
// made from config/full_body.yaml, and mocapd, mocap-sim, mocap-record and mocap-command started in them.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "config_rewrite.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {

inline const std::string kFullBody = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";

/// config/full_body.yaml with reliable keep_all mocap/imu (the sim's samples all reach mocapd, so frames
/// come at the sim's instants) and topics.skeleton at `skeleton_depth`.
inline std::string config_with(const std::filesystem::path& dir, int skeleton_depth) {
  return rewrite_config(kFullBody, dir / ("full_body_depth" + std::to_string(skeleton_depth) + ".yaml"),
                        [&](std::string& line) {
                          if (line.starts_with("  imu:") || line.starts_with("  segment:")) {
                            make_lossless(line);
                          } else if (line.starts_with("  skeleton:")) {
                            line = "  skeleton: { reliability: reliable, history: keep_last, depth: " +
                                   std::to_string(skeleton_depth) + ", durability: transient_local }";
                          }
                        });
}

/// The scratch folder, the domain and the configuration of one test; the folder stays when it fails.
struct Rig {
  explicit Rig(int index, int skeleton_depth = 1, const DomainRange& family = kRecordDomains)
      : dir(std::filesystem::temp_directory_path() /
            ("mocap-record-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
             "-" + std::to_string(getpid()))),
        domain(family.at(index)),
        shm_before(fastdds_shm_files()) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "takes");
    config = config_with(dir, skeleton_depth);
  }
  ~Rig() {
    if (::testing::Test::HasFailure()) return;
    // A process killed by SIGKILL keeps its references to the domain's port files, so the last live
    // participant does not remove them (toolchain.md §8): remove them once every participant is gone.
    if (killed) {
      remove_shm_files(unheld_shm_files(shm_before, domain));
    } else {
      expect_no_shm_leftovers(shm_before, domain);
    }
    std::filesystem::remove_all(dir);
  }
  [[nodiscard]] std::vector<std::string> dds(const char* exe) const {
    return {exe, "--config", config, "--domain", std::to_string(domain)};
  }
  ChildProcess daemon() const {
    auto argv = dds(MOCAPD_EXE);
    argv.insert(argv.end(), {"--calibration-file", (dir / "calibration.yaml").string()});
    return ChildProcess(argv, dir / "mocapd.log");
  }
  /// mocap-sim without noise (so frame instants fall on its 10 ms ticks), `seconds` of its script at `pace`.
  ChildProcess sim(double seconds, double pace = 2.0) const {
    auto argv = dds(MOCAP_SIM_EXE);
    argv.insert(argv.end(),
                {"--no-noise", "--speed", std::to_string(pace), "--duration", std::to_string(seconds)});
    return ChildProcess(argv, dir / "sim.log");
  }
  /// mocap-record with `args`, once it has matched the daemon's writers.
  std::unique_ptr<ChildProcess> recorder(const std::string& name, std::vector<std::string> args) const {
    auto argv = dds(MOCAP_RECORD_EXE);
    const auto ready = dir / (name + ".ready");
    argv.insert(argv.end(), {"--ready-file", ready.string()});
    argv.insert(argv.end(), args.begin(), args.end());
    auto p = std::make_unique<ChildProcess>(argv, dir / (name + ".log"));
    EXPECT_TRUE(wait_for_file(ready, std::chrono::seconds(15))) << name << " never matched: " << p->output();
    return p;
  }
  int command(const std::vector<std::string>& args, const std::string& log) const {
    auto argv = dds(MOCAP_COMMAND_EXE);
    argv.insert(argv.end(), args.begin(), args.end());
    ChildProcess p(argv, dir / log);
    const auto rc = p.wait(std::chrono::seconds(20));
    EXPECT_EQ(rc, 0) << p.output();
    return rc.value_or(-1);
  }

  std::filesystem::path dir;
  int domain;
  std::string config;
  std::set<std::string> shm_before;
  bool killed = false;  ///< a process of this rig was killed by SIGKILL
};

}  // namespace mocap::test
