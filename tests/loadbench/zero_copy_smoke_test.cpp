// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy as a process (writer here, its reader a second process) at a trivial load: both
// variants ran, delivered everything, and the plain one really went through data-sharing. Counts only;
// speed is the benchmark's business, not a test's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "child_process.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {
namespace {

RunResult run_bench(const std::vector<std::string>& args, const std::string& name) {
  std::vector<std::string> argv{MOCAP_BENCH_ZERO_COPY_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_to_end(argv, "mocap-bench-zero-copy-test-" + name, std::chrono::seconds(90));
}

/// The JSON lines of the output by variant.
std::map<std::string, nlohmann::json> variants(const std::string& output) {
  std::map<std::string, nlohmann::json> out;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.starts_with("{")) continue;
    auto j = nlohmann::json::parse(line);
    out[j["variant"]] = j;
  }
  return out;
}

TEST(ZeroCopyBench, BadCommandLinesExitOne) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--actors", "0"}, {"--repeat", "many"}, {"--domain", "300"}, {"--no-such-option"}}) {
    const auto r = run_bench(args, "usage");
    EXPECT_EQ(r.exit_code, 1) << args[0] << "\n" << r.output;
  }
}

TEST(ZeroCopyBench, BothVariantsDeliverEverythingAndPlainUsesDataSharing) {
  // 1 hub × 17 samples at 1 kHz for 1 s; keep_last 100 batches (100 ms) so that a loaded machine's
  // scheduling stalls lose nothing.
  const auto logs = std::filesystem::temp_directory_path() /
                    ("mocap-bench-zero-copy-test-logs-" + std::to_string(getpid()));
  const auto r = run_bench({"--actors", "1", "--duration", "1", "--repeat", "1", "--depth", "100", "--domain",
                            std::to_string(kZeroCopyDomains.at(0)), "--log-dir", logs.string()},
                           "smoke");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = variants(r.output);
  ASSERT_EQ(j.size(), 2U) << r.output;
  for (const std::string variant : {"keyed", "plain"}) {
    ASSERT_TRUE(j.contains(variant)) << r.output;
    const auto& v = j.at(variant);
    EXPECT_EQ(v["rounds"], 1) << v;
    EXPECT_EQ(v["sent"], 1000.0 * 17) << v;  // warm-up not counted
    EXPECT_GT(v["received"], 0.0) << v;
    EXPECT_EQ(v["lost"], 0.0) << v;
    EXPECT_EQ(v["write_failures"], 0.0) << v;
    EXPECT_GT(v["max_us"], 0.0) << v;
    EXPECT_LE(v["p50_us"], v["p99_us"]) << v;
    EXPECT_GT(v["writer_cpu_us_per_sample"], 0.0) << v;
    EXPECT_GT(v["reader_cpu_us_per_sample"], 0.0) << v;
  }
  EXPECT_EQ(j.at("plain")["data_sharing"], true) << r.output;
  EXPECT_EQ(j.at("keyed")["data_sharing"], false) << r.output;
  EXPECT_EQ(j.at("keyed")["reader_in_place"], false) << r.output;  // its samples are the reader's copies
  EXPECT_NE(r.output.find("data-sharing in use in every plain round"), std::string::npos) << r.output;
  std::filesystem::remove_all(logs);  // kept when an ASSERT above failed: the reader's logs say why
}

}  // namespace
}  // namespace mocap::test
