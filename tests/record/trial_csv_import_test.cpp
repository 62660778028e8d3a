// SPDX-License-Identifier: MIT
// Importing recordings into mocap-replay (docs/recording.md, "Importing recordings"): trial CSV read by
// column name, in other layouts than BROAD's and other units, with errors that name file, line and column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "child_process.hpp"
#include "mocap/clients/trial_csv.hpp"

namespace mocap::clients {
namespace {

Trial read(const std::string& text, const TrialUnits& units = {}) {
  std::istringstream in(text);
  return read_trial_csv(in, "rec.csv", units);
}

/// The CsvError of reading `text`, or "" if it read.
std::string error_of(const std::string& text, const TrialUnits& units = {}) {
  try {
    read(text, units);
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}

TEST(TrialCsvImport, ColumnsByNameInAnyOrderOthersIgnored) {
  // 14 columns: a layout the BROAD-only reader refused ("header has 14 columns, expected 10 or 15").
  const auto trial = read(
      "frame,acc_x,acc_y,acc_z,t,gyr_x,gyr_y,gyr_z,temperature,mag_x,mag_y,mag_z,battery,status\n"
      "0,0.1,0.2,9.8,0.5,1,2,3,25.5,20,0,-40,3.9,ok\n");
  ASSERT_EQ(trial.rows.size(), 1u);
  EXPECT_EQ(trial.name, "rec");
  EXPECT_FALSE(trial.has_truth);
  const auto& s = trial.rows[0].sample;
  EXPECT_EQ(trial.rows[0].t, 0.5);
  EXPECT_EQ(s.stamp_ns, 500'000'000);
  EXPECT_EQ(s.gyr_S, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.acc_S, Eigen::Vector3d(0.1, 0.2, 9.8));
  EXPECT_EQ(s.mag_S, Eigen::Vector3d(20, 0, -40));
}

TEST(TrialCsvImport, CommonSpellingsDelimitersAndUnitsInTheHeader) {
  const auto trial = read(
      "# exported by a logger\n"
      "timestamp_ns;Gyroscope X (deg/s);Gyroscope Y (deg/s);Gyroscope Z (deg/s);ax [g];ay [g];az [g]\n"
      "1500000000;180;0;-90;0;0;1\n");
  ASSERT_EQ(trial.rows.size(), 1u);
  const auto& s = trial.rows[0].sample;
  EXPECT_EQ(s.stamp_ns, 1'500'000'000);
  EXPECT_DOUBLE_EQ(s.gyr_S.x(), std::numbers::pi);
  EXPECT_DOUBLE_EQ(s.gyr_S.z(), -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(s.acc_S.z(), 9.80665);
  EXPECT_TRUE(s.mag_S.array().isNaN().all()) << "no magnetometer columns";
}

TEST(TrialCsvImport, UnitsOptionAppliesWhereTheHeaderStatesNone) {
  const auto units = parse_trial_units("ms,deg/s,g,uT");
  const auto trial = read("time,gx,gy,gz,accel_x,accel_y,accel_z\n20,90,0,0,0,0,-1\n", units);
  ASSERT_EQ(trial.rows.size(), 1u);
  EXPECT_EQ(trial.rows[0].sample.stamp_ns, 20'000'000);
  EXPECT_DOUBLE_EQ(trial.rows[0].sample.gyr_S.x(), std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(trial.rows[0].sample.acc_S.z(), -9.80665);
  EXPECT_THROW(parse_trial_units("deg/s,rad/s"), std::invalid_argument);
  EXPECT_THROW(parse_trial_units("furlongs"), std::invalid_argument);
  // A header that states a unit other than --units is refused rather than guessed.
  const auto conflict = error_of("t,gyr_x (rad/s),gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,9.8\n", units);
  EXPECT_EQ(conflict.rfind("rec.csv:", 0), 0u) << conflict;
  EXPECT_NE(conflict.find("column gyr_x (rad/s)"), std::string::npos) << conflict;
}

TEST(TrialCsvImport, ErrorsNameFileLineAndColumn) {
  const std::string header = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n";
  EXPECT_EQ(error_of(header + "0,0,0,0,0,0,9.8\n0.01,0,zero,0,0,0,9.8\n"),
            "rec.csv:3: column gyr_y: 'zero' is not a number");
  EXPECT_EQ(error_of(header + "0,0,0,0,0,9.8\n"), "rec.csv:2: has 6 fields, expected 7 (as the header)");
  EXPECT_NE(error_of("t,gyr_x,gyr_y,gyr_z\n0,0,0,0\n").find("rec.csv:1: no acc_x column"), std::string::npos);
  EXPECT_NE(error_of("# a comment\n\nt,gyr_x,gyr_y,gyr_z\n").find("rec.csv:3: no acc_x column"),
            std::string::npos)
      << "the header's own line";
  EXPECT_NE(error_of("t,gyro_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n")
                .find("column gyr_y: is spelled unlike column "
                      "gyro_x"),
            std::string::npos);
  EXPECT_NE(error_of("t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,gx\n").find("column gx: holds gyr_x"),
            std::string::npos);
  EXPECT_NE(
      error_of(header + "inf,0,0,0,0,0,9.8\n").find("rec.csv:2: column t: the time must be a finite number"),
      std::string::npos);
}

/// mocap-replay itself: a bad --units is a usage error (1), a bad file an input error (2) naming file, line
/// and column; both before any DDS entity exists.
TEST(TrialCsvImport, ReplayRefusesBadUnitsAndNamesTheBadField) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("mocap-replay-import-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto csv = dir / "bad.csv";
  std::ofstream(csv) << "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,1\n0.01,0,0,0,0,0,one\n";
  const auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(),
                {MOCAP_REPLAY_EXE, "--config", std::string(MOCAP_CONFIG_DIR) + "/single_sensor.yaml",
                 "--sensor", "imu", csv.string()});
    test::ChildProcess p(args, dir / "replay.log");
    const auto rc = p.wait(std::chrono::seconds(20));
    return std::make_pair(rc, p.output());
  };
  const auto [units_rc, units_out] = run({"--units", "furlongs"});
  EXPECT_EQ(units_rc, 1) << units_out;
  EXPECT_NE(units_out.find("--units: 'furlongs' is not a unit"), std::string::npos) << units_out;
  const auto [file_rc, file_out] = run({"--units", "g"});
  EXPECT_EQ(file_rc, 2) << file_out;
  EXPECT_NE(file_out.find(csv.string() + ":3: column az: 'one' is not a number"), std::string::npos)
      << file_out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mocap::clients
