// SPDX-License-Identifier: MIT
#include "mocap/server/filter_bank.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mocap/filters/quaternion.hpp"

namespace mocap::server {
namespace {

ServerConfig two_segments() {
  return load_config_text(R"(
server: { stale_after_s: 0.5 }
skeleton:
  segments:
    - { name: pelvis, sensor: s1 }
    - { name: thigh, sensor: s2, parent: pelvis }
)",
                          "inline");
}

filters::ImuSample moving_sample(int i) {
  filters::ImuSample s;
  s.stamp_ns = static_cast<std::int64_t>(i) * 5'000'000;
  s.gyr_S = {0.3, -0.1, 0.2 * std::sin(i * 0.01)};
  s.acc_S = {0.5, 0.2, 9.7};
  s.mag_S = {15.0, 10.0, -40.0};
  return s;
}

TEST(FilterBank, RoutesBySensorAndLeavesUnknownIdsAlone) {
  const auto config = two_segments();
  FilterBank bank(config);
  ASSERT_EQ(bank.size(), 2u);
  const auto r = bank.push("s2", 0, moving_sample(0), 0);
  ASSERT_TRUE(r.segment.has_value());
  EXPECT_EQ(bank.segment(*r.segment).name, "thigh");
  EXPECT_EQ(bank.estimate(*r.segment, 0).accepted, 1u);
  EXPECT_EQ(bank.estimate(0, 0).accepted, 0u);

  const auto u = bank.push("ghost", 0, moving_sample(1), 0);
  EXPECT_FALSE(u.segment.has_value());
  EXPECT_FALSE(bank.has_sensor("ghost"));
  EXPECT_TRUE(bank.has_sensor("s2"));
  EXPECT_EQ(bank.estimate(0, 0).accepted + bank.estimate(1, 0).accepted, 1u);
}

// A rejected sample never reaches its filter and never disturbs another sensor.
TEST(FilterBank, BadSamplesStayOnTheirSensor) {
  const auto config = two_segments();
  FilterBank bank(config);
  auto reference = filters::make_filter(config.actors.front().skeleton.segments[0].filter);
  for (int i = 0; i < 400; ++i) {
    const auto good = moving_sample(i);
    reference->update(good);
    EXPECT_TRUE(accepted(bank.push("s1", static_cast<std::uint32_t>(i), good, 0).verdict));
    auto bad = good;
    if (i % 3 == 0) bad.gyr_S.x() = std::numeric_limits<double>::quiet_NaN();
    if (i % 7 == 0) bad.stamp_ns -= 20'000'000;
    bank.push("s2", static_cast<std::uint32_t>(i), bad, 0);
  }
  const auto pelvis = bank.estimate(0, 0);
  const auto thigh = bank.estimate(1, 0);
  // Bit for bit: the bank's estimate is the filter's orientation made canonical (normalised, w >= 0).
  EXPECT_EQ((pelvis.q_SegToF - filters::canonical(reference->orientation())).norm(), 0.0);
  EXPECT_EQ(pelvis.rejected, 0u);
  EXPECT_GT(thigh.rejected, 100u);
  EXPECT_EQ(thigh.accepted + thigh.rejected, 400u);
  EXPECT_TRUE(thigh.q_SegToF.allFinite());
}

TEST(FilterBank, JointIsRelativeToParentAndHealthFollowsTime) {
  const auto config = two_segments();
  FilterBank bank(config);
  EXPECT_EQ(bank.estimate(0, 0).health, Health::kInitialising);
  for (int i = 0; i < 50; ++i) {
    bank.push("s1", static_cast<std::uint32_t>(i), moving_sample(i), 1'000'000'000);
    auto other = moving_sample(i);
    other.gyr_S = -other.gyr_S;
    bank.push("s2", static_cast<std::uint32_t>(i), other, 1'000'000'000);
  }
  const auto pelvis = bank.estimate(0, 1'200'000'000);
  const auto thigh = bank.estimate(1, 1'200'000'000);
  EXPECT_EQ(pelvis.health, Health::kOk);
  EXPECT_EQ(pelvis.q_joint, pelvis.q_SegToF);
  const filters::Quat recomposed = filters::quat_mul(pelvis.q_SegToF, thigh.q_joint);
  EXPECT_LT((recomposed - thigh.q_SegToF).norm(), 1e-12);
  EXPECT_EQ(bank.estimate(0, 1'600'000'000).health, Health::kStale);
}

// What each filter makes of its samples reaches the estimate (and from there SegmentState and
// SensorStatus): a sensor lying still comes to rest and ends its start-up phase, a moving one does not.
TEST(FilterBank, EstimatesCarryTheFilterDiagnostics) {
  const auto config = two_segments();
  FilterBank bank(config);
  EXPECT_TRUE(bank.estimate(0, 0).filter.initialising);
  for (int i = 0; i < 800; ++i) {  // 4 s at 200 Hz
    filters::ImuSample still = moving_sample(i);
    still.gyr_S.setZero();
    still.acc_S = {0.0, 0.0, 9.81};
    bank.push("s1", static_cast<std::uint32_t>(i), still, 0);
    bank.push("s2", static_cast<std::uint32_t>(i), moving_sample(i), 0);
  }
  const auto still = bank.estimate(0, 0);
  const auto moving = bank.estimate(1, 0);
  EXPECT_TRUE(still.filter.at_rest);
  EXPECT_FALSE(still.filter.initialising);
  EXPECT_TRUE(still.filter.heading_initialised);
  EXPECT_FALSE(moving.filter.at_rest);
  EXPECT_TRUE(bank.diagnostics(0).at_rest);
  EXPECT_FALSE(bank.diagnostics(1).at_rest);
  EXPECT_GT(moving.filter.gyr_bias_sigma.minCoeff(), 0.0);
}

}  // namespace
}  // namespace mocap::server
