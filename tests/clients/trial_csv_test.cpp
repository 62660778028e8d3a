// SPDX-License-Identifier: MIT
#include "mocap/clients/trial_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace mocap::clients {
namespace {

const std::filesystem::path kCsvDir = std::filesystem::path(MOCAP_TEST_DATA_DIR) / "csv";

struct BrokenFile {
  const char* name;
  int line;
  const char* says;  ///< part of the message that tells what was wrong
};

void PrintTo(const BrokenFile& f, std::ostream* os) { *os << f.name; }

class BrokenTrialCsv : public ::testing::TestWithParam<BrokenFile> {};

TEST_P(BrokenTrialCsv, ErrorNamesFileAndLine) {
  const auto path = kCsvDir / GetParam().name;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    read_trial_csv(path);
    FAIL() << "no CsvError for " << path;
  } catch (const CsvError& e) {
    const std::string what = e.what();
    const std::string prefix = path.string() + ":" + std::to_string(GetParam().line) + ": ";
    EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
    EXPECT_NE(what.find(GetParam().says), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, BrokenTrialCsv,
                         ::testing::Values(BrokenFile{"bad_header_name.csv", 1, "gyro_x"},
                                           BrokenFile{"wrong_field_count.csv", 4, "fields"},
                                           BrokenFile{"not_a_number.csv", 3, "abc"},
                                           BrokenFile{"empty.csv", 1, "empty"},
                                           BrokenFile{"nonfinite_t.csv", 5, "finite"}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.name;
                           return n.substr(0, n.find('.'));
                         });

TEST(TrialCsv, ReadsTruthNanAndMovement) {
  const Trial trial = read_trial_csv(kCsvDir / "static_level.csv");
  EXPECT_EQ(trial.name, "static_level");
  EXPECT_TRUE(trial.has_truth);
  ASSERT_EQ(trial.rows.size(), 40U);
  EXPECT_FALSE(trial.rows[4].movement);
  EXPECT_TRUE(trial.rows[5].movement);
  EXPECT_TRUE(std::isnan(trial.rows[10].truth_StoE(0)));
  EXPECT_EQ(trial.rows[2].sample.stamp_ns, 7'000'000);
  EXPECT_EQ(trial.rows[2].sample.acc_S.z(), 9.81);
}

TEST(OrientationCsv, RoundTripsExactDoubles) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<OrientationRow> rows{
      {0.0, {1.0, 0.0, 0.0, 0.0}},
      {0.1, {1.0 / 3.0, -2.0 / 3.0, 0.2 + 0.1, -1e-300}},
      {123456.789012345, {std::sqrt(0.5), 5e-324, -0.0, std::nextafter(1.0, 2.0)}},
      {1e9 + 0.5, {nan, nan, nan, nan}},
  };
  const auto path = std::filesystem::path(::testing::TempDir()) / "mocap_orientation_roundtrip.csv";
  write_orientation_csv(path, rows);
  const auto back = read_orientation_csv(path);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].t, rows[i].t) << "row " << i;
    for (int k = 0; k < 4; ++k) {
      if (std::isnan(rows[i].q_StoE(k))) {
        EXPECT_TRUE(std::isnan(back[i].q_StoE(k))) << "row " << i;
      } else {
        EXPECT_EQ(back[i].q_StoE(k), rows[i].q_StoE(k)) << "row " << i << " component " << k;
      }
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mocap::clients
