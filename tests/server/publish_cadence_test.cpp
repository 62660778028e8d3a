// SPDX-License-Identifier: MIT
// PublishCadence: frames and statuses come due a period after the last one; a change brings a status early.
#include "publish_cadence.hpp"

#include <gtest/gtest.h>

namespace mocap::server {
namespace {

using std::chrono::milliseconds;

TEST(PublishCadence, EachComesDueAPeriodAfterTheLastOne) {
  const PublishCadence::Clock::time_point t0{};
  PublishCadence cadence(10.0, 0.5, t0);  // a frame every 100 ms, a status every 500 ms
  EXPECT_EQ(cadence.next(), t0 + milliseconds(100));
  EXPECT_FALSE(cadence.frame_due(t0 + milliseconds(99)));
  EXPECT_TRUE(cadence.frame_due(t0 + milliseconds(130)));
  EXPECT_EQ(cadence.next(), t0 + milliseconds(230));  // from when it was seen due, not from when it was
  EXPECT_FALSE(cadence.status_due(t0 + milliseconds(499), false));
  const auto since = cadence.status_due(t0 + milliseconds(600), false);
  ASSERT_TRUE(since);
  EXPECT_DOUBLE_EQ(*since, 0.6);
  EXPECT_DOUBLE_EQ(cadence.since_status(t0 + milliseconds(700)), 0.1);
}

TEST(PublishCadence, AChangeBringsTheStatusAtOnce) {
  const PublishCadence::Clock::time_point t0{};
  PublishCadence cadence(30.0, 1.0, t0);
  const auto since = cadence.status_due(t0 + milliseconds(250), true);
  ASSERT_TRUE(since);
  EXPECT_DOUBLE_EQ(*since, 0.25);
  EXPECT_FALSE(cadence.status_due(t0 + milliseconds(1200), false));  // a period after the early one
  EXPECT_TRUE(cadence.status_due(t0 + milliseconds(1250), false));
}

}  // namespace
}  // namespace mocap::server
