// SPDX-License-Identifier: MIT
#include "mocap/server/ingest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <vector>

#include "mocap/clients/trial_csv.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/robust_two_stage_ekf.hpp"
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
    EXPECT_EQ(check.check(i, s, s.stamp_ns), Verdict::kAccepted);
  }
  EXPECT_EQ(check.counters().accepted, 10u);
  EXPECT_EQ(check.counters().rejected(), 0u);
  EXPECT_TRUE(check.last_error().empty());
}

TEST(Ingest, NanGyroOrAccelIsRejectedNanMagIsAbsent) {
  IngestCheck check{IngestConfig{}};
  auto a = sample_at(1);
  a.gyr_S.x() = kNaN;
  EXPECT_EQ(check.check(0, a, a.stamp_ns), Verdict::kRejectedNonFinite);
  auto b = sample_at(2);
  b.acc_S.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check.check(1, b, b.stamp_ns), Verdict::kRejectedNonFinite);
  auto c = sample_at(3);
  c.mag_S.setConstant(kNaN);
  EXPECT_EQ(check.check(2, c, c.stamp_ns), Verdict::kAccepted);
  EXPECT_EQ(check.counters().mag_dropped, 0u);
  auto d = sample_at(4);
  d.mag_S.y() = kNaN;
  EXPECT_EQ(check.check(3, d, d.stamp_ns), Verdict::kAccepted);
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
  EXPECT_EQ(check.check(0, a, a.stamp_ns), Verdict::kRejectedOutOfRange);
  auto b = sample_at(2);
  b.acc_S.x() = 51.0;
  EXPECT_EQ(check.check(1, b, b.stamp_ns), Verdict::kRejectedOutOfRange);
  EXPECT_EQ(check.counters().rejected_out_of_range, 2u);
}

TEST(Ingest, DuplicateAndBackwardStampsAreRejected) {
  IngestCheck check{IngestConfig{}};
  auto s0 = sample_at(1000);
  auto dup = sample_at(1000);
  auto back = sample_at(500);
  auto next = sample_at(2000);
  EXPECT_EQ(check.check(0, s0, s0.stamp_ns), Verdict::kAccepted);
  EXPECT_EQ(check.check(1, dup, dup.stamp_ns), Verdict::kRejectedStampOrder);
  EXPECT_EQ(check.check(2, back, back.stamp_ns), Verdict::kRejectedStampOrder);
  EXPECT_EQ(check.check(3, next, next.stamp_ns), Verdict::kAccepted);
  EXPECT_EQ(check.counters().rejected_stamp_order, 2u);
}

/// Checks one sample per stamp of `stamps`, on consecutive sequence numbers, each of which must be accepted;
/// returns the stamps they went on with.
std::vector<std::int64_t> given_stamps(IngestCheck& check, std::initializer_list<std::int64_t> stamps) {
  std::uint32_t seq = 0;
  std::vector<std::int64_t> given;
  for (const std::int64_t stamp : stamps) {
    auto s = sample_at(stamp);
    EXPECT_EQ(check.check(seq++, s, stamp), Verdict::kAccepted) << stamp;
    given.push_back(s.stamp_ns);
  }
  return given;
}

TEST(Ingest, ANewSampleWithARepeatedStampIsGivenThePeriodAfterItsPredecessor) {
  IngestCheck check{IngestConfig{}};
  // 2.5 ms apart (400 Hz); the logger stamped the fourth with the third's stamp, the fifth with its own.
  EXPECT_EQ(given_stamps(check, {0, 2'500'000, 5'000'000, 5'000'000, 10'000'000, 12'500'000}),
            (std::vector<std::int64_t>{0, 2'500'000, 5'000'000, 7'500'000, 10'000'000, 12'500'000}));
  EXPECT_EQ(check.counters().restamped, 1u);
  EXPECT_EQ(check.counters().rejected(), 0u);
}

TEST(Ingest, StampsGivenStayIncreasingWhenARepeatedStampsPeriodOvershot) {
  IngestCheck check{IngestConfig{}};
  // The sample after the repeat comes early (its own stamp before the 30 ms given to the repeat).
  EXPECT_EQ(given_stamps(check, {0, 10'000'000, 20'000'000, 20'000'000, 25'000'000, 40'000'000}),
            (std::vector<std::int64_t>{0, 10'000'000, 20'000'000, 30'000'000, 30'001'000, 40'000'000}));
}

TEST(Ingest, TheSameSampleTwiceOrARepeatBeforeTheRateIsKnownIsRefused) {
  IngestCheck check{IngestConfig{}};
  auto a = sample_at(0);
  auto a_again = sample_at(0);
  EXPECT_EQ(check.check(0, a, 0), Verdict::kAccepted);
  EXPECT_EQ(check.check(1, a_again, 0), Verdict::kRejectedStampOrder) << "no period to give it yet";
  auto b = sample_at(10'000'000);
  auto b_delivered_twice = sample_at(10'000'000);
  EXPECT_EQ(check.check(2, b, 10'000'000), Verdict::kAccepted);
  EXPECT_EQ(check.check(2, b_delivered_twice, 10'000'000), Verdict::kRejectedStampOrder);
  EXPECT_EQ(check.counters().restamped, 0u);
  EXPECT_EQ(check.counters().rejected_stamp_order, 2u);
}

// What a repeated stamp means for a filter: 1 % of a 400 Hz stream carries its predecessor's stamp. Given
// the period after it, every sample is filtered as if its stamp had been right. Refused (as mocapd did),
// its reading is lost: its successor's rate is integrated over both periods, which loses the turn of a
// short burst (a heel strike's shock is a sample or two at 400 Hz). Here a turn of 8 rad/s lasts one
// sample every 50, and every other such sample repeats its predecessor's stamp.
TEST(Ingest, RepeatedStampsLoseNoneOfTheMotion) {
  constexpr std::int64_t kPeriodNs = 2'500'000;
  constexpr std::int64_t kSamples = 4000;  // 10 s
  const auto burst = [](std::int64_t i) { return i % 50 == 7; };
  const auto repeats_stamp = [](std::int64_t i) { return i % 100 == 7; };
  const auto heading_after = [&](bool repeat_stamps, bool refuse_repeats) {
    IngestCheck check{IngestConfig{}};
    filters::RobustTwoStageEkf filter;
    std::uint64_t filtered = 0;
    for (std::int64_t i = 0; i < kSamples; ++i) {
      filters::ImuSample s;
      s.stamp_ns = (repeat_stamps && repeats_stamp(i) ? i - 1 : i) * kPeriodNs;
      s.gyr_S = {0.0, 0.0, burst(i) ? 8.0 : 0.0};  // about up: no correction can undo a lost turn
      s.acc_S = {0.0, 0.0, 9.81};
      s.mag_S.setConstant(kNaN);
      if (repeat_stamps && repeats_stamp(i) && refuse_repeats) continue;
      if (!accepted(check.check(static_cast<std::uint32_t>(i), s, s.stamp_ns))) continue;
      filter.update(s);
      ++filtered;
    }
    EXPECT_EQ(filtered, refuse_repeats ? kSamples - kSamples / 100 : kSamples);
    return filter.state().q_StoE;
  };
  const filters::Quat truth = heading_after(false, false);
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double restamped_deg = filters::angle_between(heading_after(true, false), truth) * kDeg;
  const double refused_deg = filters::angle_between(heading_after(true, true), truth) * kDeg;
  std::printf("10 s with 1 %% repeated stamps: heading %.2g deg off given the period, %.3g deg refused\n",
              restamped_deg, refused_deg);
  EXPECT_LT(restamped_deg, 1e-6);
  // 40 lost bursts of 8 rad/s x 2.5 ms: 46 degrees.
  EXPECT_GT(refused_deg, 40.0);
}

TEST(Ingest, SequenceGapsAreCountedAcrossWrapAround) {
  IngestCheck check{IngestConfig{}};
  std::int64_t t = 0;
  for (std::uint32_t seq : {0xFFFFFFFEU, 0xFFFFFFFFU, 2U, 3U, 7U}) {
    auto s = sample_at(t += 1000);
    EXPECT_TRUE(accepted(check.check(seq, s, s.stamp_ns)));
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
  EXPECT_EQ(check.check(0, a, a.stamp_ns), Verdict::kAccepted);
  EXPECT_EQ(check.check(1, b, b.stamp_ns), Verdict::kAccepted);
  EXPECT_EQ(check.check(2, c, c.stamp_ns), Verdict::kAcceptedAfterGap);
  EXPECT_EQ(check.counters().gap_resets, 1u);
}

// One glitch (a far-future stamp, a stray publisher) costs that sample only: the stream goes on.
TEST(Ingest, AnIsolatedFarFutureStampIsRejectedAndTheStreamGoesOn) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  for (std::int64_t t = 0; t < 100; ++t) {
    auto s = sample_at(t * 10'000'000);
    if (t == 50) s.stamp_ns = std::int64_t{1} << 62;  // ~146 years ahead
    const Verdict v = check.check(seq++, s, t * 10'000'000);
    EXPECT_EQ(v, t == 50 ? Verdict::kRejectedStampOrder : Verdict::kAccepted) << t;
  }
  EXPECT_EQ(check.counters().accepted, 99u);
  EXPECT_EQ(check.counters().rejected_stamp_order, 1u);
  EXPECT_EQ(check.counters().clock_resets, 0u);
}

/// Feeds `n` samples 10 ms apart on the sensor clock from `first_stamp`, received 10 ms apart from
/// `first_receive`, and returns the verdicts.
std::vector<Verdict> feed(IngestCheck& check, std::uint32_t& seq, std::int64_t first_stamp,
                          std::int64_t first_receive, int n) {
  std::vector<Verdict> out;
  for (int i = 0; i < n; ++i) {
    // In 64 bits: i * 10'000'000 overflows int from i = 215 (UBSan).
    const std::int64_t step = std::int64_t{i} * 10'000'000;
    auto s = sample_at(first_stamp + step);
    out.push_back(check.check(seq++, s, first_receive + step));
  }
  return out;
}

// Found by imu_sample_fuzz (corpus/imu_sample/regression_mag_overflow.bin): finite components whose length
// overflows a double made the filter's first orientation NaN. Such a field is absent, as a NaN one is.
TEST(Ingest, AMagnetometerWhoseLengthOverflowsIsAbsent) {
  IngestCheck check{IngestConfig{}};
  auto huge = sample_at(1);
  huge.mag_S = Eigen::Vector3d(1.7e308, 0.0, -1.7e308);
  ASSERT_TRUE(huge.mag_S.allFinite());
  EXPECT_EQ(check.check(0, huge, huge.stamp_ns), Verdict::kAccepted);
  EXPECT_FALSE(huge.has_mag());
  EXPECT_EQ(check.counters().mag_dropped, 1u);
  auto large = sample_at(2);
  large.mag_S = Eigen::Vector3d(1e150, 0.0, -1e150);  // its length still fits: a field in some unit
  EXPECT_EQ(check.check(1, large, large.stamp_ns), Verdict::kAccepted);
  EXPECT_TRUE(large.has_mag());
  EXPECT_EQ(check.counters().mag_dropped, 1u);
}

// A sensor that reboots starts its clock again from 0: after kResyncRun samples of the new clock it is
// followed again (its filter restarted), however long it had run before.
TEST(Ingest, ARebootedClockIsFollowedAfterAShortRun) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  const std::int64_t hour = 3'600'000'000'000;
  feed(check, seq, hour, 0, 100);
  seq = 0;  // the sensor's counter restarts too
  const auto after = feed(check, seq, 0, 1'000'000'000, 20);
  for (int i = 0; i < kResyncRun - 1; ++i) EXPECT_EQ(after[i], Verdict::kRejectedStampOrder) << i;
  EXPECT_EQ(after[kResyncRun - 1], Verdict::kAcceptedAfterClockReset);
  for (std::size_t i = kResyncRun; i < after.size(); ++i) EXPECT_EQ(after[i], Verdict::kAccepted) << i;
  EXPECT_EQ(check.counters().clock_resets, 1u);
  EXPECT_EQ(check.counters().rejected_stamp_order, static_cast<std::uint64_t>(kResyncRun - 1));
  EXPECT_EQ(check.counters().sequence_gaps, 0u) << "the new counter is the new baseline";
}

// Replaying a whole trial a second time into a running mocapd: stamps start again from the beginning.
TEST(Ingest, ATrialReplayedAgainIsFollowedAfterAShortRun) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  feed(check, seq, 0, 0, 1000);
  const auto again = feed(check, seq, 0, 20'000'000'000, 1000);
  EXPECT_EQ(std::count(again.begin(), again.end(), Verdict::kAccepted), 1000 - kResyncRun);
  EXPECT_EQ(check.counters().clock_resets, 1u);
}

// A clock that steps forward while the samples keep coming (e.g. a time sync) is not a silence.
TEST(Ingest, AForwardClockStepWhileStreamingIsFollowedAfterAShortRun) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  feed(check, seq, 0, 0, 50);
  const auto stepped = feed(check, seq, 500'000'000'000, 500'000'000, 10);
  EXPECT_EQ(stepped[0], Verdict::kRejectedStampOrder);
  EXPECT_EQ(stepped[kResyncRun - 1], Verdict::kAcceptedAfterClockReset);
  EXPECT_EQ(check.counters().clock_resets, 1u);
}

// A sensor that stops and comes back is taken at once: it was silent about as long as its stamps jumped.
TEST(Ingest, ASensorBackFromSilenceIsAcceptedAtOnce) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  feed(check, seq, 0, 0, 50);
  const auto back = feed(check, seq, 3'000'000'000, 3'000'000'000, 5);
  EXPECT_EQ(back[0], Verdict::kAcceptedAfterGap);
  EXPECT_EQ(back[1], Verdict::kAccepted);
  EXPECT_EQ(check.counters().gap_resets, 1u);
  EXPECT_EQ(check.counters().clock_resets, 0u);
}

// Out-of-line samples that do not agree with each other never make a run: no resync on noise.
TEST(Ingest, ScatteredBadStampsNeverResynchronise) {
  IngestCheck check{IngestConfig{}};
  std::uint32_t seq = 0;
  std::int64_t t = 0;
  for (int i = 0; i < 200; ++i) {
    auto s = sample_at(t);
    if (i % 2 == 1) s.stamp_ns = (i % 4 == 1 ? 1 : -1) * (std::int64_t{1} << 40) * i;
    const Verdict v = check.check(seq++, s, t);
    if (i % 2 == 0) {
      EXPECT_EQ(v, Verdict::kAccepted) << i;
      t += 10'000'000;
    }
  }
  EXPECT_EQ(check.counters().clock_resets, 0u);
  EXPECT_EQ(check.counters().rejected_stamp_order, 100u);
}

// Stamps at the ends of int64 must not overflow any difference (UBSan checks this in the sanitizer build).
TEST(Ingest, ExtremeStampsAreJudgedWithoutOverflow) {
  IngestCheck check{IngestConfig{}};
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  std::uint32_t seq = 0;
  for (const std::int64_t stamp : {kMin, kMax, kMin + 1, std::int64_t{0}, kMax - 1, kMin, kMax}) {
    auto s = sample_at(stamp);
    const std::int64_t receive = seq % 2 == 0 ? kMin : kMax;
    check.check(seq++, s, receive);
  }
  EXPECT_EQ(check.counters().accepted + check.counters().rejected(), 7u);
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
      ASSERT_TRUE(accepted(check.check(seq++, row.sample, row.sample.stamp_ns))) << name << " t=" << row.t;
    EXPECT_EQ(check.counters().accepted, trial.rows.size());
    EXPECT_EQ(check.counters().gap_resets, 0u);
  }
}

}  // namespace
}  // namespace mocap::server
