// SPDX-License-Identifier: MIT
// mocapd's command line without DDS: --check-config never creates a participant.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "child_process.hpp"

namespace mocap::test {
namespace {

RunResult run_mocapd(std::vector<std::string> args, const std::string& tag) {
  args.insert(args.begin(), MOCAPD_EXE);
  return run_to_end(args, "mocapd-cli-" + tag, std::chrono::seconds(20));
}

TEST(MocapdCli, CheckConfigAcceptsTheExamples) {
  for (const char* name :
       {"full_body.yaml", "upper_body.yaml", "single_sensor.yaml", "broad_replay.yaml", "feet_only.yaml"}) {
    const auto r =
        run_mocapd({"--config", std::string(MOCAP_CONFIG_DIR) + "/" + name, "--check-config"}, "ok");
    EXPECT_EQ(r.exit_code, 0) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("configuration ok"), std::string::npos) << r.output;
    // The effective configuration, one line per key.
    EXPECT_NE(r.output.find("config: dds.transport = shm"), std::string::npos) << r.output;
  }
}

TEST(MocapdCli, CheckConfigListsEveryErrorAndFails) {
  const std::string file = std::string(MOCAP_TEST_DATA_DIR) + "/config/many_errors.yaml";
  const auto r = run_mocapd({"--config", file, "--check-config"}, "bad");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(file + ":4: dds.transport: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file + ":10: skeleton.segments[1].name: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("4 error(s)"), std::string::npos) << r.output;
}

TEST(MocapdCli, SyntaxErrorNamesFileAndLine) {
  const std::string file = std::string(MOCAP_TEST_DATA_DIR) + "/config/syntax_error.yaml";
  const auto r = run_mocapd({"--config", file, "--check-config"}, "syntax");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(file + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("YAML syntax"), std::string::npos) << r.output;
}

TEST(MocapdCli, HelpAndVersion) {
  const auto help = run_mocapd({"--help"}, "help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* flag : {"--config", "--check-config", "--log-level", "--domain", "--version"}) {
    EXPECT_NE(help.output.find(flag), std::string::npos) << flag;
  }
  const auto version = run_mocapd({"--version"}, "version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("mocapd "), std::string::npos) << version.output;
}

TEST(MocapdCli, WrongArgumentsExitOneWithAMessage) {
  const auto unknown = run_mocapd({"--config", "x.yaml", "--bogus"}, "bogus");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.output.find("--bogus"), std::string::npos) << unknown.output;
  const auto missing = run_mocapd({}, "no_config");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("--config"), std::string::npos) << missing.output;
}

TEST(MocapdCli, UnreadableFileIsNamedWithoutALineNumber) {
  const auto r = run_mocapd({"--config", "/nonexistent/mocap.yaml", "--check-config"}, "unreadable");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent/mocap.yaml: cannot open file"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace mocap::test
