// SPDX-License-Identifier: MIT
// Shared by the DDS tests: per-test domain ids, scratch directories, the mocapd/replay/record chain.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "config_rewrite.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"
#include "mocap_test_domains.hpp"
#include "required_data.hpp"

namespace mocap::test {

/// The domain of tests/dds test `index` (tests/test_domains.cmake lists the indexes).
inline int test_domain(int index) { return kDdsDomains.at(index); }

/// A fresh scratch directory, removed when the test passes (kept for reading when it fails). Each is its
/// own, also two of one test (the same chain with and without security must not share files).
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> made{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        std::filesystem::temp_directory_path() / ("mocap-" + std::string(info->name()) + "-" +
                                                  std::to_string(getpid()) + "-" + std::to_string(made++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::string kReplayConfig = std::string(MOCAP_CONFIG_DIR) + "/broad_replay.yaml";

/// `source` (a configuration of config/) with its `  transport: shm` line (and the comment after it)
/// replaced by `transport_lines`, written to `out`.
inline std::string config_with(const std::filesystem::path& source, const std::string& transport_lines,
                               const std::filesystem::path& out) {
  bool replaced = false;
  rewrite_config(source, out, [&](std::string& line) {
    if (line != "  transport: shm" && !line.starts_with("  transport: shm ")) return;
    line = transport_lines;
    replaced = true;
  });
  EXPECT_TRUE(replaced) << source << " has no '  transport: shm' line";
  return out.string();
}

/// config/broad_replay.yaml with its `transport: shm` line replaced, written to `out`.
inline std::string replay_config_with(const std::string& transport_lines, const std::filesystem::path& out) {
  return config_with(kReplayConfig, transport_lines, out);
}

/// mocapd (config/broad_replay.yaml unless told otherwise) plus the clients around it, on one test domain.
class Chain {
 public:
  explicit Chain(const ScratchDir& dir, int domain, std::string config = kReplayConfig)
      : dir_(dir.path()), domain_(std::to_string(domain)), config_(std::move(config)) {}

  /// Gives mocap-record and mocap-replay configurations of their own (with DDS-Security: their own
  /// identities); by default they use mocapd's.
  void set_client_configs(std::string record, std::string replay) {
    record_config_ = std::move(record);
    replay_config_ = std::move(replay);
  }

  void start_daemon() {
    daemon_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{MOCAPD_EXE, "--config", config_, "--domain", domain_, "--log-level", "info",
                                 "--calibration-file", (dir_ / "calibration.yaml").string()},
        dir_ / "mocapd.log");
  }

  /// Starts mocap-record for `segment` until `count` rows, waiting until it has matched mocapd's writer.
  ChildProcess& start_record(const std::string& segment, std::size_t count) {
    return start_record(segment, {"--count", std::to_string(count)});
  }
  /// The same with other stop options (`--idle S`, or none: until a signal); writes `segment`.csv.
  ChildProcess& start_record(const std::string& segment, const std::vector<std::string>& stop_options,
                             const std::string& name = {}) {
    const std::string file = name.empty() ? segment : name;
    const auto ready = dir_ / (file + ".ready");
    std::vector<std::string> argv{
        MOCAP_RECORD_EXE, "--config", record_config_.empty() ? config_ : record_config_,
        "--domain",       domain_,    "--segment",
        segment,          "--out",    (dir_ / (file + ".csv")).string(),
        "--timeout",      "60",       "--ready-file",
        ready.string()};
    argv.insert(argv.end(), stop_options.begin(), stop_options.end());
    records_.push_back(std::make_unique<ChildProcess>(argv, dir_ / (file + ".record.log")));
    EXPECT_TRUE(wait_for_file(ready, std::chrono::seconds(15)))
        << "mocap-record " << file << " never matched";
    // Matching is asymmetric: the recorder has seen mocapd's writer, but mocapd's writer may match the
    // recorder a little later (seen on UDPv4 under load: the first 22 ms of a replay lost); mocapd logs
    // its side. The recorders of a chain run side by side, so each new one raises the count.
    const auto matched =
        std::string(dds::kSegmentTopic) + ": " + std::to_string(records_.size()) + " matched readers";
    EXPECT_TRUE(wait_for_output(*daemon_, matched, std::chrono::seconds(15)))
        << "mocapd never logged '" << matched << "'\n"
        << daemon_->output();
    return *records_.back();
  }

  /// Runs mocap-replay as fast as possible over (sensor id, file) pairs, with `options` (e.g. --batch 17)
  /// besides; returns its exit code.
  std::optional<int> replay(const std::vector<std::pair<std::string, std::filesystem::path>>& sources,
                            const std::vector<std::string>& options = {}) {
    std::vector<std::string> argv{
        MOCAP_REPLAY_EXE, "--config", replay_config_.empty() ? config_ : replay_config_, "--domain", domain_,
        "--speed",        "max"};
    argv.insert(argv.end(), options.begin(), options.end());
    for (const auto& [sensor, file] : sources) {
      argv.push_back("--sensor");
      argv.push_back(sensor);
    }
    for (const auto& [sensor, file] : sources) argv.push_back(file.string());
    ChildProcess replay(argv, dir_ / "replay.log");
    const auto rc = replay.wait(std::chrono::seconds(60));
    if (rc != 0) ADD_FAILURE() << "mocap-replay: " << replay.output();
    return rc;
  }

  /// SIGTERM to mocapd, which must drain and exit 0.
  void stop_daemon() {
    daemon_->signal(SIGTERM);
    const auto rc = daemon_->wait(std::chrono::seconds(15));
    EXPECT_EQ(rc, 0) << daemon_->output();
  }

  /// The CSV of the recorder of `name` (its segment, unless start_record was given a name).
  [[nodiscard]] std::filesystem::path recorded(const std::string& name) const {
    return dir_ / (name + ".csv");
  }
  [[nodiscard]] const std::string& config() const { return config_; }
  [[nodiscard]] ChildProcess& daemon() { return *daemon_; }

 private:
  std::filesystem::path dir_;
  std::string domain_;
  std::string config_;
  std::string record_config_;
  std::string replay_config_;
  std::unique_ptr<ChildProcess> daemon_;
  std::vector<std::unique_ptr<ChildProcess>> records_;
};

/// The first `rows` data lines of a BROAD trial (with its header) as a new file.
inline std::filesystem::path head_of(const std::filesystem::path& trial, std::size_t rows,
                                     const std::filesystem::path& out) {
  std::ifstream in(trial);
  std::ofstream o(out);
  std::string line;
  for (std::size_t i = 0; i <= rows && std::getline(in, line); ++i) o << line << '\n';
  return out;
}

/// mocap-eval --out on `trial` with the filter of config/broad_replay.yaml (its defaults): the offline
/// estimate, the reference for what mocapd must publish.
inline std::filesystem::path evaluate_offline(const std::filesystem::path& trial,
                                              const std::filesystem::path& dir) {
  const auto config = server::load_config(kReplayConfig);
  const std::string filter(filters::filter_name(config.filter));
  const auto out_dir = dir / ("eval-" + trial.stem().string());
  ChildProcess eval({MOCAP_EVAL_EXE, "--filter", filter, "--out", out_dir.string(), trial.string()},
                    dir / "eval.log");
  EXPECT_EQ(eval.wait(std::chrono::seconds(60)), 0) << eval.output();
  return out_dir / trial.filename();
}

/// Both files hold the same number of rows, with equal t (to 1 ns) and rotations within `tol` per
/// quaternion component; returns the largest difference seen (infinity when the rows do not pair up).
inline double expect_same_orientations(const std::filesystem::path& actual,
                                       const std::filesystem::path& expected, double tol) {
  const auto a = clients::read_orientation_csv(actual);
  const auto e = clients::read_orientation_csv(expected);
  constexpr double kUnpaired = std::numeric_limits<double>::infinity();
  EXPECT_EQ(a.size(), e.size()) << actual << " vs " << expected;
  if (a.size() != e.size()) return kUnpaired;
  double worst = 0.0;
  std::size_t worst_row = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t, e[i].t, 1e-9) << "row " << i;
    if (std::abs(a[i].t - e[i].t) > 1e-9) return kUnpaired;
    // q and −q are one rotation (mocapd publishes w ≥ 0; a filter may not).
    const double d = std::min((a[i].q_StoE - e[i].q_StoE).cwiseAbs().maxCoeff(),
                              (a[i].q_StoE + e[i].q_StoE).cwiseAbs().maxCoeff());
    if (!(d <= worst)) {
      worst = d;
      worst_row = i;
    }
  }
  EXPECT_LE(worst, tol) << "worst row " << worst_row;
  return worst;
}

}  // namespace mocap::test
