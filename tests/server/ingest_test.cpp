// SPDX-License-Identifier: MIT
#include "mocap/server/ingest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "mocap/clients/trial_csv.hpp"
#include "required_data.hpp"

namespace mocap::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

filters::ImuSample sample_at(std::int64_t stamp_ns) {
  filters::ImuSample s;
  s.stamp_ns = stamp_ns;
  s.gyr_S = {0.01, 0.02, 0.03};
  s.acc_S = {0.0, 0.0, 9.81};
  s.mag_S = {20.0, 0.0, -40.0};
  return s;
}

TEST(Ingest, AcceptsIncreasingStamps) {
  IngestCheck check{IngestConfig{}};
  for (std::uint32_t i = 0; i < 10; ++i) {
    auto s = sample_at(i * 10'000'000);
    EXPECT_EQ(check.check(i, s), Verdict::kAccepted);
  }
  EXPECT_EQ(check.counters().accepted, 10u);
  EXPECT_EQ(check.counters().rejected(), 0u);
  EXPECT_TRUE(check.last_error().empty());
}

TEST(Ingest, NanGyroOrAccelIsRejectedNanMagIsAbsent) {
  IngestCheck check{IngestConfig{}};
  auto a = sample_at(1);
  a.gyr_S.x() = kNaN;
  EXPECT_EQ(check.check(0, a), Verdict::kRejectedNonFinite);
  auto b = sample_at(2);
  b.acc_S.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check.check(1, b), Verdict::kRejectedNonFinite);
  auto c = sample_at(3);
  c.mag_S.setConstant(kNaN);
  EXPECT_EQ(check.check(2, c), Verdict::kAccepted);
  EXPECT_EQ(check.counters().mag_dropped, 0u);
  auto d = sample_at(4);
  d.mag_S.y() = kNaN;
  EXPECT_EQ(check.check(3, d), Verdict::kAccepted);
  EXPECT_FALSE(d.has_mag());
  EXPECT_EQ(check.counters().mag_dropped, 1u);
  EXPECT_EQ(check.counters().rejected_non_finite, 2u);
  EXPECT_EQ(check.counters().accepted, 2u);
  EXPECT_FALSE(check.last_error().empty());
}

TEST(Ingest, OutOfRangeIsRejected) {
  IngestConfig config;
  config.gyro_max = 10.0;
  config.accel_max = 50.0;
  IngestCheck check{config};
  auto a = sample_at(1);
  a.gyr_S.y() = -10.5;
  EXPECT_EQ(check.check(0, a), Verdict::kRejectedOutOfRange);
  auto b = sample_at(2);
  b.acc_S.x() = 51.0;
  EXPECT_EQ(check.check(1, b), Verdict::kRejectedOutOfRange);
  EXPECT_EQ(check.counters().rejected_out_of_range, 2u);
}

TEST(Ingest, DuplicateAndBackwardStampsAreRejected) {
  IngestCheck check{IngestConfig{}};
  auto s0 = sample_at(1000);
  auto dup = sample_at(1000);
  auto back = sample_at(500);
  auto next = sample_at(2000);
  EXPECT_EQ(check.check(0, s0), Verdict::kAccepted);
  EXPECT_EQ(check.check(1, dup), Verdict::kRejectedStampOrder);
  EXPECT_EQ(check.check(2, back), Verdict::kRejectedStampOrder);
  EXPECT_EQ(check.check(3, next), Verdict::kAccepted);
  EXPECT_EQ(check.counters().rejected_stamp_order, 2u);
}

TEST(Ingest, SequenceGapsAreCountedAcrossWrapAround) {
  IngestCheck check{IngestConfig{}};
  std::int64_t t = 0;
  for (std::uint32_t seq : {0xFFFFFFFEU, 0xFFFFFFFFU, 2U, 3U, 7U}) {
    auto s = sample_at(t += 1000);
    EXPECT_TRUE(accepted(check.check(seq, s)));
  }
  EXPECT_EQ(check.counters().sequence_gaps, 2u + 3u);  // 0, 1 and 4, 5, 6 missing
}

TEST(Ingest, LongStampGapAsksForAFilterRestart) {
  IngestConfig config;
  config.dt_max_s = 0.1;
  IngestCheck check{config};
  auto a = sample_at(0);
  auto b = sample_at(100'000'000);
  auto c = sample_at(300'000'000);
  EXPECT_EQ(check.check(0, a), Verdict::kAccepted);
  EXPECT_EQ(check.check(1, b), Verdict::kAccepted);
  EXPECT_EQ(check.check(2, c), Verdict::kAcceptedAfterGap);
  EXPECT_EQ(check.counters().gap_resets, 1u);
}

// The daemon must feed the same samples as mocap-eval, so the defaults must accept every BROAD sample.
TEST(Ingest, DefaultsAcceptEveryBroadSample) {
  MOCAP_REQUIRE(::mocap::test::broad_missing("24_disturbed_tapping_A.csv"));
  MOCAP_REQUIRE(::mocap::test::broad_missing("07_undisturbed_fast_rotation_B.csv"));
  const std::filesystem::path dir = ::mocap::test::broad_dir();
  // The trials with the largest accelerations and rotation rates.
  for (const char* name : {"24_disturbed_tapping_A.csv", "07_undisturbed_fast_rotation_B.csv"}) {
    const auto trial = clients::read_trial_csv(dir / name);
    IngestCheck check{IngestConfig{}};
    std::uint32_t seq = 0;
    for (auto row : trial.rows)
      ASSERT_TRUE(accepted(check.check(seq++, row.sample))) << name << " t=" << row.t;
    EXPECT_EQ(check.counters().accepted, trial.rows.size());
    EXPECT_EQ(check.counters().gap_resets, 0u);
  }
}

}  // namespace
}  // namespace mocap::server
