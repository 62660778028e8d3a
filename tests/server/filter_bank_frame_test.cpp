// SPDX-License-Identifier: MIT
// FilterBank::frame() with real filters on exact IMU data: two sensors on one body turning about the
// vertical, sampled at different rates and instants. Each segment's latest estimate belongs to its own
// last sample; the frame brings both to one instant, where they agree with the truth and each other.
// And reset_heading(): a turn of the skeleton frame about up, the same for every segment.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "body_truth.hpp"
#include "mocap/filters/conventions.hpp"
#include "mocap/server/filter_bank.hpp"
#include "quat_matchers.hpp"

namespace mocap::server {
namespace {

using test::kDegToRad;
using test::Quat;

ServerConfig two_segments() {
  return load_config_text(R"(
server: { stale_after_s: 0.5 }
filter: { rotation_compensation: false }  # exact_sample's readings are the stamp's instant's
skeleton:
  segments:
    - { name: pelvis, sensor: A }
    - { name: thigh, sensor: B, parent: pelvis }
)",
                          "two_segments.yaml");
}

const Eigen::Vector3d kField_E(0.0, 20.0, -40.0);  ///< µT, ENU: north and down
const Eigen::Vector3d kUp_E(0.0, 0.0, 1.0);

/// The reading of a sensor at orientation q (sensor → earth) turning at gyr_S.
filters::ImuSample exact_sample(std::int64_t stamp_ns, const Quat& q_StoE, const Eigen::Vector3d& gyr_S) {
  const Quat q_EtoS = test::conjugate(q_StoE);
  filters::ImuSample s;
  s.stamp_ns = stamp_ns;
  s.gyr_S = gyr_S;
  s.acc_S = test::turned(q_EtoS, filters::kStandardGravity * kUp_E);
  s.mag_S = test::turned(q_EtoS, kField_E);
  return s;
}

constexpr double kRate = 1.0;            ///< rad/s about up
constexpr double kYaw0 = 0.3;            ///< rad at stamp 0
constexpr std::int64_t kA = 10'000'000;  ///< 100 Hz
constexpr std::int64_t kB = 33'333'333;  ///< 30 Hz
constexpr std::int64_t kStart = 1'000'000'000;
constexpr std::int64_t kBOffset = 7'000'000;

double yaw_at(std::int64_t stamp_ns) { return kYaw0 + kRate * static_cast<double>(stamp_ns) * 1e-9; }
Quat truth_at(std::int64_t stamp_ns) { return test::rot_z(yaw_at(stamp_ns)); }

/// Feeds A (100 Hz from kStart) and B (30 Hz, 7 ms later) in stamp order up to `end_ns`, B only up to
/// `b_end_ns`; the receiving clock equals the stamps.
struct Feeder {
  FilterBank& bank;
  std::int64_t next_a = kStart;
  std::int64_t next_b = kStart + kBOffset;
  std::uint32_t seq_a = 0;
  std::uint32_t seq_b = 0;
  std::int64_t last_a = 0;
  std::int64_t last_b = 0;

  void run(std::int64_t end_ns, std::int64_t b_end_ns) {
    const Eigen::Vector3d gyr(0.0, 0.0, kRate);
    while (next_a <= end_ns || (next_b <= b_end_ns && next_b <= end_ns)) {
      const bool take_b = next_b <= b_end_ns && next_b <= end_ns && (next_b < next_a || next_a > end_ns);
      if (take_b) {
        EXPECT_TRUE(
            accepted(bank.push("B", seq_b++, exact_sample(next_b, truth_at(next_b), gyr), next_b).verdict));
        last_b = next_b;
        next_b += kB;
      } else {
        EXPECT_TRUE(
            accepted(bank.push("A", seq_a++, exact_sample(next_a, truth_at(next_a), gyr), next_a).verdict));
        last_a = next_a;
        next_a += kA;
      }
    }
  }
};

TEST(FilterBankFrame, AlignsSegmentsSampledAtDifferentInstants) {
  const ServerConfig config = two_segments();
  FilterBank bank(config);
  Feeder feed{bank};
  // Stop 25 ms after one of B's samples: A is then 23 ms (1.3°) ahead of B.
  const std::int64_t b_last = kStart + kBOffset + 90 * kB;
  const std::int64_t end = b_last + 25'000'000;
  feed.run(end, end);
  ASSERT_EQ(feed.last_b, b_last);
  ASSERT_EQ(feed.last_a, end - end % kA);
  ASSERT_GT(feed.last_a - feed.last_b, 20'000'000);

  // Per-sample estimates: each at its own last stamp, so they differ by the turn in between.
  const SegmentEstimate a = bank.estimate(0, end);
  const SegmentEstimate b = bank.estimate(1, end);
  EXPECT_EQ(a.stamp_ns, feed.last_a);
  EXPECT_EQ(b.stamp_ns, feed.last_b);
  EXPECT_QUAT_NEAR(a.q_SegToF, truth_at(feed.last_a), 0.5 * kDegToRad);
  EXPECT_QUAT_NEAR(b.q_SegToF, truth_at(feed.last_b), 0.5 * kDegToRad);
  EXPECT_GT(test::rotation_angle(a.q_SegToF, b.q_SegToF), 1.0 * kDegToRad);

  // The frame: both at the older of the two latest stamps.
  const auto frame = bank.frame(end);
  ASSERT_EQ(frame.size(), 2u);
  EXPECT_EQ(bank.frame_stamp_ns(), std::min(feed.last_a, feed.last_b));
  const Quat truth = truth_at(bank.frame_stamp_ns());
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frame[i].health, Health::kOk);
    EXPECT_EQ(frame[i].stamp_ns, bank.frame_stamp_ns());
    EXPECT_QUAT_NEAR(frame[i].q_SegToF, truth, 0.5 * kDegToRad);
    EXPECT_TRUE(bank.frame_sensors()[i].ready);
  }
  EXPECT_QUAT_NEAR(frame[0].q_SegToF, frame[1].q_SegToF, 0.3 * kDegToRad);
  // Same orientation at one instant: the joint is (near) the identity, unlike the per-sample one.
  EXPECT_QUAT_NEAR(frame[1].q_joint, Quat(1, 0, 0, 0), 0.3 * kDegToRad);
  EXPECT_GT(test::rotation_angle(b.q_joint, Quat(1, 0, 0, 0)), 1.0 * kDegToRad);

  // B stops; once it is stale (0.5 s) it no longer holds the frame back: the frame follows A.
  feed.run(end + 600'000'000, 0);
  const std::int64_t now = feed.last_a;
  ASSERT_GT(now - feed.last_b, 500'000'000);
  EXPECT_TRUE(bank.stale(1, now));
  const auto later = bank.frame(now);
  EXPECT_EQ(bank.frame_stamp_ns(), feed.last_a);
  EXPECT_EQ(later[0].stamp_ns, feed.last_a);
  EXPECT_EQ(later[0].health, Health::kOk);
  EXPECT_QUAT_NEAR(later[0].q_SegToF, truth_at(feed.last_a), 0.5 * kDegToRad);
  EXPECT_EQ(later[1].health, Health::kStale);
  EXPECT_EQ(later[1].stamp_ns, feed.last_b);  // its last estimate, not brought to the frame's instant
  EXPECT_FALSE(bank.frame_sensors()[1].ready);
}

// A sensor that reboots starts its clock again from 0 while the others keep theirs: once it is followed
// again (after its re-synchronising run) the frame still brings it to the others' instant, on the root's
// clock, instead of dragging every segment back to its small stamps.
TEST(FilterBankFrame, ASensorWithAnotherClockIsBroughtToTheRootsInstant) {
  const ServerConfig config = two_segments();
  FilterBank bank(config);
  const Eigen::Vector3d gyr(0.0, 0.0, kRate);
  constexpr std::int64_t kDelay = 1'000'000;                // 1 ms from sample to mocapd
  constexpr std::int64_t kReboot = kStart + 3'000'000'000;  // host time of B's reboot
  std::uint32_t seq_a = 0;
  std::uint32_t seq_b = 0;
  for (std::int64_t host = kStart; host < kStart + 5'000'000'000; host += kA) {
    bank.push("A", seq_a++, exact_sample(host, truth_at(host), gyr), host + kDelay);
    // B samples 4 ms after A; after its reboot its stamps count from 0 again.
    const std::int64_t b_host = host + 4'000'000;
    const std::int64_t b_stamp = b_host < kReboot ? b_host : b_host - kReboot;
    if (b_host == kReboot - 6'000'000) seq_b = 0;
    auto b = exact_sample(b_stamp, truth_at(b_host), gyr);
    bank.push("B", seq_b++, b, b_host + kDelay);
  }
  const std::int64_t now = kStart + 5'000'000'000 + kDelay;
  EXPECT_EQ(bank.ingest(1).counters().clock_resets, 1u);
  const auto frame = bank.frame(now);
  // On the root's (A's) clock, the older of the two latest host instants: A's last sample.
  const std::int64_t last_a = kStart + 5'000'000'000 - kA;
  EXPECT_NEAR(static_cast<double>(bank.frame_stamp_ns() - last_a), 0.0, 1e3);
  const Quat truth = truth_at(bank.frame_stamp_ns());
  EXPECT_QUAT_NEAR(frame[0].q_SegToF, truth, 0.5 * kDegToRad);
  EXPECT_QUAT_NEAR(frame[1].q_SegToF, truth, 0.5 * kDegToRad) << "B brought to A's instant";
  // Each segment's stamp in the frame is on its own clock.
  EXPECT_EQ(frame[0].stamp_ns, bank.frame_stamp_ns());
  EXPECT_NEAR(static_cast<double>(frame[1].stamp_ns - (bank.frame_stamp_ns() - kReboot)), 0.0, 1e5);
}

/// Orientation from ZYX Euler angles, written out: rot_z(yaw) ⊗ rot_y(pitch) ⊗ rot_x(roll).
Quat zyx(double roll, double pitch, double yaw) {
  return test::hamilton(test::hamilton(test::rot_z(yaw), test::rot_y(pitch)), test::rot_x(roll));
}

TEST(FilterBankFrame, ResetHeadingTurnsEverySegmentAboutUpOnly) {
  const ServerConfig config = two_segments();
  FilterBank bank(config);
  const Quat q_A = zyx(10.0 * kDegToRad, -20.0 * kDegToRad, 70.0 * kDegToRad);
  const Quat q_B = zyx(-15.0 * kDegToRad, 30.0 * kDegToRad, -40.0 * kDegToRad);
  for (std::uint32_t k = 0; k < 100; ++k) {
    const std::int64_t stamp = kStart + k * kA;
    bank.push("A", k, exact_sample(stamp, q_A, Eigen::Vector3d::Zero()), stamp);
    bank.push("B", k, exact_sample(stamp + kBOffset, q_B, Eigen::Vector3d::Zero()), stamp + kBOffset);
  }
  const std::int64_t now = kStart + 100 * kA;
  const SegmentEstimate raw_A = bank.estimate(0, now);
  const SegmentEstimate raw_B = bank.estimate(1, now);
  EXPECT_QUAT_NEAR(raw_A.q_SegToF, q_A, 0.5 * kDegToRad);
  EXPECT_FALSE(bank.calibrated(0));

  // Identity mountings and a heading: segment → F is rot_z(−heading) ⊗ sensor → E.
  const double heading = 0.8;
  Calibration calibration{"npose", heading, {{"A", Quat(1, 0, 0, 0)}, {"B", Quat(1, 0, 0, 0)}}};
  bank.set_calibration(calibration);
  ASSERT_TRUE(bank.calibrated(0) && bank.calibrated(1) && bank.all_calibrated());
  const std::vector<SegmentEstimate> before = {bank.estimate(0, now), bank.estimate(1, now)};
  EXPECT_QUAT_NEAR(before[0].q_SegToF, test::hamilton(test::rot_z(-heading), raw_A.q_SegToF), 1e-12);
  EXPECT_QUAT_NEAR(before[1].q_SegToF, test::hamilton(test::rot_z(-heading), raw_B.q_SegToF), 1e-12);

  bank.reset_heading();
  const std::vector<SegmentEstimate> after = {bank.estimate(0, now), bank.estimate(1, now)};
  // after = rot_z(δ) ⊗ before with one δ for all: the correction is a pure rotation about up.
  std::vector<Quat> delta;
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    delta.push_back(test::correction_rotation(after[i].q_SegToF, before[i].q_SegToF));
    EXPECT_NEAR(test::inclination_angle(delta.back()), 0.0, 1e-12);
    // Up, seen from the segment, is unchanged: so are roll and pitch.
    const Eigen::Vector3d up_before = test::turned(test::conjugate(before[i].q_SegToF), kUp_E);
    const Eigen::Vector3d up_after = test::turned(test::conjugate(after[i].q_SegToF), kUp_E);
    EXPECT_LT((up_after - up_before).norm(), 1e-12);
    EXPECT_NEAR(after[i].euler.roll, before[i].euler.roll, 1e-12);
    EXPECT_NEAR(after[i].euler.pitch, before[i].euler.pitch, 1e-12);
    EXPECT_TRUE(after[i].calibrated);
  }
  EXPECT_QUAT_NEAR(delta[0], delta[1], 1e-12);
  // The root faces +x: its forward axis has no sideways component, and its Euler yaw is 0.
  const Eigen::Vector3d forward = test::turned(after[0].q_SegToF, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()), 0.0, 1e-12);
  EXPECT_NEAR(after[0].euler.yaw, 0.0, 1e-12);
  // The frame heading took in the root's yaw: F is now E turned by heading + yaw(before).
  const Eigen::Vector3d forward_before = test::turned(before[0].q_SegToF, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(test::wrap_angle(bank.calibration().heading_rad -
                               (heading + std::atan2(forward_before.y(), forward_before.x()))),
              0.0, 1e-12);
  // The frame agrees with the per-sample estimates of these static sensors.
  const auto frame = bank.frame(now);
  EXPECT_NEAR(frame[0].euler.yaw, 0.0, 1e-9);
  EXPECT_QUAT_NEAR(frame[1].q_SegToF, after[1].q_SegToF, 1e-9);
}

}  // namespace
}  // namespace mocap::server
