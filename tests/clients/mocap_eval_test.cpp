// SPDX-License-Identifier: MIT
// mocap-eval as a user runs it: exit codes and messages, its --out/--json files, and its metrics against
// the independent tools/broad_metrics.py on a BROAD trial.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mocap/clients/trial_csv.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "required_data.hpp"

namespace mocap::clients {
namespace {

namespace fs = std::filesystem;

const fs::path kCsvDir = fs::path(MOCAP_TEST_DATA_DIR) / "csv";
const std::string kBroadTrial = "02_undisturbed_slow_rotation_B.csv";

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string quoted(const std::string& arg) {
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch directory per test, removed afterwards.
class EvalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("mocap_eval_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult run(const std::string& program, const std::vector<std::string>& args) const {
    std::string cmd = quoted(program);
    for (const auto& a : args) cmd += " " + quoted(a);
    cmd += " >" + quoted((dir_ / "stdout").string()) + " 2>" + quoted((dir_ / "stderr").string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout");
    r.err = slurp(dir_ / "stderr");
    return r;
  }
  RunResult eval(const std::vector<std::string>& args) const { return run(MOCAP_EVAL_EXE, args); }

  fs::path dir_;
};

TEST_F(EvalTest, UnknownSetNameIsABadCommandLineAndNamed) {
  const RunResult r = eval({"--set", "no_such_param=1", (kCsvDir / "static_level.csv").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no_such_param"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("static_level"), std::string::npos) << "nothing may run:\n" << r.out;
}

TEST_F(EvalTest, BadValueAndInvalidParameterAreBadCommandLines) {
  const RunResult bad = eval({"--set", "gyro_noise=fast", (kCsvDir / "static_level.csv").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("gyro_noise"), std::string::npos) << bad.err;
  const RunResult invalid = eval({"--set", "accel_noise=-1", (kCsvDir / "static_level.csv").string()});
  EXPECT_EQ(invalid.exit_code, 1);
  EXPECT_NE(invalid.err.find("accel_noise"), std::string::npos) << invalid.err;
}

TEST_F(EvalTest, MissingFileFailsClearly) {
  const std::string missing = (dir_ / "no_such_trial.csv").string();
  const RunResult r = eval({missing});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST_F(EvalTest, MalformedCsvIsAnInvalidInputWithFileAndLine) {
  const fs::path broken = kCsvDir / "not_a_number.csv";
  const RunResult r = eval({(kCsvDir / "static_level.csv").string(), broken.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(broken.string() + ":3:"), std::string::npos) << r.err;
}

TEST_F(EvalTest, HelpListsFiltersAndTheChosenFiltersParameters) {
  const RunResult r = eval({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const auto* s :
       {"two_stage_ekf", "single_ekf", "madgwick", "gyro_noise", "gyro white noise", "--sweep"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing from\n" << r.out;
  }
  const RunResult madgwick = eval({"--filter", "madgwick", "--help"});
  EXPECT_EQ(madgwick.exit_code, 0);
  EXPECT_NE(madgwick.out.find("beta"), std::string::npos) << madgwick.out;
}

TEST_F(EvalTest, OutWritesTheFiltersOutputPerRowAndNoTruthIsNa) {
  const fs::path trial_path = kCsvDir / "static_level_no_truth.csv";
  const fs::path json = dir_ / "m.json";
  const RunResult r = eval({"--filter", "madgwick", "--set", "beta=0.2", "--out", (dir_ / "out").string(),
                            "--json", json.string(), trial_path.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("n/a"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("beta=0.2"), std::string::npos) << "effective parameters missing:\n" << r.out;

  const Trial trial = read_trial_csv(trial_path);
  const auto rows = read_orientation_csv(dir_ / "out" / trial_path.filename());
  ASSERT_EQ(rows.size(), trial.rows.size());
  auto params = *filters::default_params("madgwick");
  ASSERT_FALSE(filters::set_param(params, "beta", "0.2"));
  const auto filter = filters::make_filter(params);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    filter->update(trial.rows[i].sample);
    EXPECT_EQ(rows[i].t, trial.rows[i].t) << "row " << i;
    EXPECT_EQ(rows[i].q_StoE, filter->orientation()) << "row " << i;
  }

  const auto doc = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(doc["filter"], "madgwick");
  EXPECT_EQ(doc["params"]["beta"], 0.2);
  EXPECT_TRUE(doc["trials"]["static_level_no_truth"]["total_rmse_deg"].is_null()) << doc.dump();
  EXPECT_TRUE(doc["mean"]["total_rmse_deg"].is_null()) << doc.dump();
}

TEST_F(EvalTest, RefusesToOverwriteAnInput) {
  fs::copy_file(kCsvDir / "static_level.csv", dir_ / "static_level.csv");
  const RunResult r = eval({"--out", dir_.string(), (dir_ / "static_level.csv").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "static_level.csv"), slurp(kCsvDir / "static_level.csv"));
}

TEST_F(EvalTest, SweepRanksCombinationsAndPrintsTheBestAsSetList) {
  const fs::path json = dir_ / "sweep.json";
  const RunResult r = eval({"--filter", "madgwick", "--sweep", "beta=0.05,0.5", "--json", json.string(),
                            (kCsvDir / "static_level.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("best: --filter madgwick --set beta="), std::string::npos) << r.out;
  const auto doc = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(doc["combinations"].size(), 2U);
  EXPECT_LE(doc["combinations"][0]["mean"]["total_rmse_deg"].get<double>(),
            doc["combinations"][1]["mean"]["total_rmse_deg"].get<double>());
}

TEST_F(EvalTest, SweepRejectsBadValuesAndTrialsWithoutTruth) {
  const RunResult bad = eval({"--sweep", "k_a=1,-1", (kCsvDir / "static_level.csv").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("k_a"), std::string::npos) << bad.err;
  const RunResult no_truth = eval({"--sweep", "k_a=1,2", (kCsvDir / "static_level_no_truth.csv").string()});
  EXPECT_EQ(no_truth.exit_code, 2);
  EXPECT_NE(no_truth.err.find("truth"), std::string::npos) << no_truth.err;
}

TEST_F(EvalTest, MetricsAgreeWithIndependentPythonOnBroad) {
  MOCAP_REQUIRE(::mocap::test::broad_missing(kBroadTrial));
  MOCAP_REQUIRE(
      std::string(MOCAP_PYTHON3).empty()
          ? std::optional<std::string>("no python3 found at configure time: run scripts/install-deps.sh")
          : std::nullopt);
  const fs::path trial = ::mocap::test::broad_dir() / kBroadTrial;
  const RunResult e =
      eval({"--out", (dir_ / "out").string(), "--json", (dir_ / "eval.json").string(), trial.string()});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const RunResult p =
      run(MOCAP_PYTHON3, {MOCAP_BROAD_METRICS_PY, trial.string(), (dir_ / "out" / kBroadTrial).string(),
                          "--json", (dir_ / "py.json").string()});
  ASSERT_EQ(p.exit_code, 0) << p.err;

  const std::string stem = fs::path(kBroadTrial).stem().string();
  const auto cpp = nlohmann::json::parse(slurp(dir_ / "eval.json"))["trials"][stem];
  const auto py = nlohmann::json::parse(slurp(dir_ / "py.json"))["trials"][stem];
  EXPECT_GT(cpp["samples"].get<int>(), 0);
  EXPECT_EQ(cpp["samples"], py["samples"]);
  for (const auto* key : {"total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg"}) {
    ASSERT_TRUE(cpp[key].is_number() && py[key].is_number())
        << key << ": " << cpp.dump() << " vs " << py.dump();
    EXPECT_NEAR(cpp[key].get<double>(), py[key].get<double>(), 0.01) << key;
  }
}

}  // namespace
}  // namespace mocap::clients
