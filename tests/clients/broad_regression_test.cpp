// SPDX-License-Identifier: MIT
// BROAD regression: the default filter, run in-process over the 12 development trials, must keep the
// accuracy claimed for it, and must stay ahead of the paper-faithful two-stage EKF.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <iostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "mocap/clients/broad_metrics.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "required_data.hpp"

namespace mocap::clients {
namespace {

namespace fs = std::filesystem;

// The default filter's mean RMSEs (deg) over the 12 trials as the docs claim them (row "robust_two_stage_ekf,
// defaults" of docs/results/2026-12-accuracy-broad.md §1), from `mocap-eval ../shared/data/broad/*.csv`.
// The margins allow for compilers and libm; a real regression costs more.
constexpr double kClaimedMeanTotalDeg = 1.808;
constexpr double kClaimedMeanHeadingDeg = 1.595;
constexpr double kClaimedMeanInclinationDeg = 0.690;
constexpr double kTotalMarginDeg = 0.02;
constexpr double kHeadingMarginDeg = 0.02;
constexpr double kInclinationMarginDeg = 0.01;

// The development trials of ../shared/data/broad/README.md ("Trials in this folder").
constexpr std::array<std::string_view, 12> kTrials = {
    "02_undisturbed_slow_rotation_B",
    "05_undisturbed_slow_rotation_with_breaks_B",
    "07_undisturbed_fast_rotation_B",
    "09_undisturbed_fast_rotation_with_breaks_B",
    "11_undisturbed_slow_translation_B",
    "16_undisturbed_fast_translation_B",
    "18_undisturbed_fast_translation_with_breaks_B",
    "21_undisturbed_fast_combined",
    "24_disturbed_tapping_A",
    "27_disturbed_phone_vibration_B",
    "30_disturbed_stationary_magnet_C",
    "34_disturbed_attached_magnet_3cm",
};

/// BROAD's truth is sensor→ENU, so the estimates must be too.
bool is_enu(const filters::FilterParams& params) {
  return std::visit([](const auto& p) { return p.earth_frame == filters::EarthFrame::kEnu; }, params);
}

BroadRmse evaluate(const filters::FilterParams& params, const Trial& trial) {
  const auto filter = filters::make_filter(params);
  std::vector<filters::Quat> estimates;
  estimates.reserve(trial.rows.size());
  for (const TrialRow& row : trial.rows) {
    filter->update(row.sample);
    estimates.push_back(filter->orientation());
  }
  return broad_rmse(trial, estimates);
}

struct Results {
  std::vector<BroadRmse> robust;
  std::vector<BroadRmse> paper;
};

/// Both filters over every trial, on two threads (even and odd trials); exceptions reach get().
Results evaluate_all(const fs::path& dir, const filters::FilterParams& robust,
                     const filters::FilterParams& paper) {
  Results results{std::vector<BroadRmse>(kTrials.size()), std::vector<BroadRmse>(kTrials.size())};
  const auto every_other = [&](std::size_t first) {
    for (std::size_t i = first; i < kTrials.size(); i += 2) {
      const Trial trial = read_trial_csv(dir / (std::string(kTrials[i]) + ".csv"));
      results.robust[i] = evaluate(robust, trial);
      results.paper[i] = evaluate(paper, trial);
    }
  };
  auto odd = std::async(std::launch::async, every_other, std::size_t{1});
  every_other(0);
  odd.get();
  return results;
}

TEST(BroadRegression, DefaultFilterKeepsItsClaimedAccuracyAndBeatsThePaperFilter) {
  MOCAP_REQUIRE(::mocap::test::broad_missing());
  const fs::path dir = ::mocap::test::broad_dir();
  for (std::string_view name : kTrials) {
    ASSERT_TRUE(fs::is_regular_file(dir / (std::string(name) + ".csv")))
        << "missing " << name << ".csv in " << dir;
  }
  const filters::FilterParams robust = *filters::default_params(filters::kFilterNames[0]);
  const filters::FilterParams paper = *filters::default_params("two_stage_ekf");
  ASSERT_EQ(filters::filter_name(robust), "robust_two_stage_ekf");
  ASSERT_TRUE(is_enu(robust) && is_enu(paper));

  const Results results = evaluate_all(dir, robust, paper);
  for (std::size_t i = 0; i < kTrials.size(); ++i) {
    EXPECT_TRUE(results.robust[i].valid()) << kTrials[i] << " has no samples with truth";
  }
  const BroadRmse mean = mean_rmse(results.robust);
  const BroadRmse paper_mean = mean_rmse(results.paper);
  std::cout << "BROAD mean RMSE (deg) over " << kTrials.size() << " trials: robust_two_stage_ekf total "
            << mean.total_deg << ", heading " << mean.heading_deg << ", inclination " << mean.inclination_deg
            << "; two_stage_ekf total " << paper_mean.total_deg << ", inclination "
            << paper_mean.inclination_deg << "\n";
  EXPECT_LE(mean.total_deg, kClaimedMeanTotalDeg + kTotalMarginDeg);
  EXPECT_LE(mean.heading_deg, kClaimedMeanHeadingDeg + kHeadingMarginDeg);
  EXPECT_LE(mean.inclination_deg, kClaimedMeanInclinationDeg + kInclinationMarginDeg);
  EXPECT_GT(paper_mean.total_deg, mean.total_deg);
  EXPECT_GT(paper_mean.inclination_deg, mean.inclination_deg);
}

}  // namespace
}  // namespace mocap::clients
