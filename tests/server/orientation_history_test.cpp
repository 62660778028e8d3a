// SPDX-License-Identifier: MIT
// OrientationHistory against an analytic rotation at a constant rate about a fixed axis: the slerp
// between two of its samples is the rotation itself at the intermediate instant, so interpolation must be
// exact (to rounding), wherever the bracket is in the ring.
#include "mocap/server/orientation_history.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "body_truth.hpp"
#include "quat_matchers.hpp"

namespace mocap::server {
namespace {

using test::Quat;

/// q(t) = q0 ⊗ rot(axis, ω t): constant body rate ω about a fixed axis.
struct ConstantRate {
  Quat q0 = test::random_unit_quats(1, 3).front();
  Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  double rate = 3.0;  ///< rad/s

  [[nodiscard]] Quat at(std::int64_t stamp_ns) const {
    return test::hamilton(q0, test::axis_angle(axis, rate * static_cast<double>(stamp_ns) * 1e-9));
  }
};

/// Uneven stamps 5 ms to 40 ms apart, from 1 s.
std::vector<std::int64_t> uneven_stamps(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> gap(5'000'000, 40'000'000);
  std::vector<std::int64_t> stamps{1'000'000'000};
  while (stamps.size() < count) stamps.push_back(stamps.back() + gap(rng));
  return stamps;
}

/// Random instants strictly between each pair of consecutive stamps in [first, last).
std::vector<std::int64_t> between(const std::vector<std::int64_t>& stamps, std::size_t first,
                                  std::size_t last, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::int64_t> out;
  for (std::size_t i = first; i + 1 < last; ++i) {
    std::uniform_int_distribution<std::int64_t> inside(stamps[i] + 1, stamps[i + 1] - 1);
    for (int k = 0; k < 3; ++k) out.push_back(inside(rng));
  }
  return out;
}

TEST(OrientationHistory, SlerpBetweenSamplesIsTheAnalyticRotation) {
  const ConstantRate motion;
  const auto stamps = uneven_stamps(40, 11);
  OrientationHistory history;
  EXPECT_TRUE(history.empty());
  for (const auto s : stamps) history.push(s, motion.at(s));
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.oldest_stamp(), stamps.front());
  EXPECT_EQ(history.latest_stamp(), stamps.back());
  for (const auto s : stamps) EXPECT_QUAT_NEAR(history.at(s), motion.at(s), 1e-12) << "at sample " << s;
  for (const auto t : between(stamps, 0, stamps.size(), 12)) {
    const Quat q = history.at(t);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_QUAT_NEAR(q, motion.at(t), 1e-12) << "at " << t;
  }
}

TEST(OrientationHistory, ClampsOutsideTheStoredSpan) {
  const ConstantRate motion;
  const auto stamps = uneven_stamps(10, 13);
  OrientationHistory history;
  for (const auto s : stamps) history.push(s, motion.at(s));
  // Never extrapolated: before the oldest and after the latest sample, that sample exactly.
  for (const std::int64_t before : {std::int64_t{1}, std::int64_t{500'000'000}, stamps.front() - 1}) {
    EXPECT_EQ(history.at(before), motion.at(stamps.front())) << before;
  }
  for (const std::int64_t after : {stamps.back() + 1, stamps.back() + 1'000'000'000}) {
    EXPECT_EQ(history.at(after), motion.at(stamps.back())) << after;
  }
  // One sample: that sample at every instant.
  OrientationHistory single;
  single.push(stamps[3], motion.at(stamps[3]));
  EXPECT_EQ(single.oldest_stamp(), single.latest_stamp());
  for (const std::int64_t t : {stamps[3] - 7, stamps[3], stamps[3] + 7}) {
    EXPECT_EQ(single.at(t), motion.at(stamps[3]));
  }
  history.clear();
  EXPECT_TRUE(history.empty());
}

TEST(OrientationHistory, KeepsOnlyTheLast64Samples) {
  ASSERT_EQ(OrientationHistory::kCapacity, 64u);
  const ConstantRate motion;
  const std::size_t pushed = 150;  // wraps the ring twice, not at a multiple of its size
  const auto stamps = uneven_stamps(pushed, 17);
  OrientationHistory history;
  for (const auto s : stamps) history.push(s, motion.at(s));
  const std::size_t first_kept = pushed - OrientationHistory::kCapacity;
  EXPECT_EQ(history.oldest_stamp(), stamps[first_kept]);
  EXPECT_EQ(history.latest_stamp(), stamps.back());
  // Between the first dropped and the first kept sample, the kept one: the dropped are gone.
  for (const auto t : between(stamps, first_kept - 1, first_kept + 1, 18)) {
    EXPECT_EQ(history.at(t), motion.at(stamps[first_kept])) << t;
  }
  // Every bracket of the kept span, across the ring's wrap, still interpolates exactly.
  for (const auto t : between(stamps, first_kept, pushed, 19)) {
    EXPECT_QUAT_NEAR(history.at(t), motion.at(t), 1e-12) << "at " << t;
  }
  // After clear() the history starts afresh.
  history.clear();
  history.push(stamps.back() + 10, motion.at(stamps.back() + 10));
  EXPECT_EQ(history.oldest_stamp(), stamps.back() + 10);
  EXPECT_EQ(history.latest_stamp(), stamps.back() + 10);
}

// q and −q are one rotation: a filter may hand out either, and interpolation must not take the long way.
TEST(OrientationHistory, SignOfStoredQuaternionsDoesNotMatter) {
  const ConstantRate motion;
  const auto stamps = uneven_stamps(50, 23);
  OrientationHistory plain;
  OrientationHistory flipped;
  std::mt19937_64 rng(24);
  std::bernoulli_distribution flip(0.5);
  for (const auto s : stamps) {
    plain.push(s, motion.at(s));
    flipped.push(s, flip(rng) ? Quat(-motion.at(s)) : motion.at(s));
  }
  for (const auto t : between(stamps, 0, stamps.size(), 25)) {
    EXPECT_QUAT_NEAR(flipped.at(t), motion.at(t), 1e-12) << "at " << t;
    EXPECT_QUAT_NEAR(flipped.at(t), plain.at(t), 1e-12) << "at " << t;
  }
}

}  // namespace
}  // namespace mocap::server
