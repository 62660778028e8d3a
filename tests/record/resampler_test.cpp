// SPDX-License-Identifier: MIT
// Resampling the skeleton frames' irregular instants to a BVH's fixed Frame Time.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mocap/filters/quaternion.hpp"
#include "mocap/record/pose.hpp"

namespace mocap::record {
namespace {

constexpr std::int64_t kMs = 1'000'000;

Pose turned(double yaw_rad, double x) {
  Pose p;
  p.root_position = {x, 0.0, 1.0};
  p.joints = {filters::yaw_rotation(yaw_rad)};
  return p;
}

double yaw_of(const Pose& p) { return filters::rotation_vector(p.joints[0]).z(); }

TEST(Resampler, GridStartsAtTheFirstPoseAndInterpolatesBetweenPoses) {
  Resampler r(50.0);  // 20 ms
  std::vector<Pose> out;
  ASSERT_TRUE(r.push(1000 * kMs, turned(0.0, 0.0), out));
  ASSERT_EQ(out.size(), 1u);  // grid 0 is the first pose itself
  EXPECT_EQ(r.grid_ns(0), 1000 * kMs);
  EXPECT_EQ(r.grid_ns(1), 1020 * kMs);
  ASSERT_TRUE(r.push(1030 * kMs, turned(0.3, 3.0), out));  // covers 1020
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(yaw_of(out[1]), 0.2, 1e-12);  // 2/3 of the way, on the great circle
  EXPECT_NEAR(out[1].root_position.x(), 2.0, 1e-12);
  ASSERT_TRUE(r.push(1040 * kMs, turned(0.4, 4.0), out));  // a pose on the grid is taken as it is
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].joints[0], turned(0.4, 4.0).joints[0]);
  EXPECT_EQ(out[2].root_position, turned(0.4, 4.0).root_position);
}

TEST(Resampler, OlderPoseIgnoredSameInstantReplaces) {
  Resampler r(100.0);
  std::vector<Pose> out;
  r.push(0, turned(0.0, 0.0), out);
  r.push(5 * kMs, turned(0.1, 0.0), out);
  EXPECT_FALSE(r.push(4 * kMs, turned(1.0, 0.0), out));
  EXPECT_TRUE(r.push(5 * kMs, turned(0.2, 0.0), out));  // same instant, newer data
  out.clear();
  r.push(15 * kMs, turned(0.4, 0.0), out);  // grid 10 ms: halfway from 0.2 to 0.4
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(yaw_of(out[0]), 0.3, 1e-12);
}

TEST(Resampler, HoldsAcrossAPause) {
  Resampler r(10.0, 500 * kMs);  // 100 ms grid
  std::vector<Pose> out;
  r.push(0, turned(0.0, 0.0), out);
  r.push(2000 * kMs, turned(1.0, 0.0), out);  // 2 s without a frame
  ASSERT_EQ(out.size(), 21u);
  for (std::size_t k = 1; k < 20; ++k) EXPECT_EQ(yaw_of(out[k]), 0.0) << k;
  EXPECT_NEAR(yaw_of(out[20]), 1.0, 1e-12);
}

TEST(Resampler, GridOfSixtyHertzHitsEveryFiftyMillisecondsExactly) {
  Resampler r(60.0);
  std::vector<Pose> out;
  r.push(7, turned(0.0, 0.0), out);
  EXPECT_EQ(r.grid_ns(3), 7 + 50 * kMs);
  EXPECT_EQ(r.grid_ns(3 * 1200), 7 + 60'000 * kMs);  // a minute later, still on the nanosecond
}

TEST(Interpolate, TakesTheShorterWay) {
  const auto a = turned(std::numbers::pi - 0.1, 0.0);
  const auto b = turned(-std::numbers::pi + 0.1, 0.0);  // 0.2 rad further, across ±π
  const auto mid = interpolate(a, b, 0.5);
  EXPECT_NEAR(std::abs(yaw_of(mid)), std::numbers::pi, 1e-9);
}

}  // namespace
}  // namespace mocap::record
