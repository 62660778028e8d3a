// SPDX-License-Identifier: MIT
#include "mocap/clients/broad_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "mocap/filters/quaternion.hpp"

namespace mocap::clients {
namespace {

using filters::Quat;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Written out here rather than taken from filters/, so that the metric is checked against plain formulas.
Quat about(const Eigen::Vector3d& axis, double deg) {
  const double half = deg * std::numbers::pi / 360.0;
  const Eigen::Vector3d v = axis.normalized() * std::sin(half);
  return {std::cos(half), v.x(), v.y(), v.z()};
}

Quat mul(const Quat& a, const Quat& b) { return filters::quat_mul<double>(a, b); }

/// Truth orientations that are tilted and turned, so that an earth-frame error differs from a sensor-frame
/// one.
std::vector<Quat> generic_truths() {
  return {Quat(1, 0, 0, 0), about({1, 0, 0}, 30), mul(about({0, 0, 1}, 120), about({1, 1, 0}, 70)),
          about({0.3, -0.5, 0.8}, 170)};
}

Trial make_trial(const std::vector<Quat>& truths, const std::vector<bool>& movement) {
  Trial trial;
  trial.name = "synthetic";
  trial.has_truth = true;
  for (std::size_t i = 0; i < truths.size(); ++i) {
    TrialRow row;
    row.t = static_cast<double>(i) * 0.01;
    row.truth_StoE = truths[i];
    row.movement = movement[i];
    trial.rows.push_back(row);
  }
  return trial;
}

Trial make_trial(const std::vector<Quat>& truths) {
  return make_trial(truths, std::vector<bool>(truths.size(), true));
}

/// Each estimate = error ⊗ truth: `error` applied in the earth frame.
std::vector<Quat> with_earth_error(const std::vector<Quat>& truths, const Quat& error) {
  std::vector<Quat> out;
  for (const auto& q : truths) out.push_back(mul(error, q));
  return out;
}

TEST(BroadMetrics, EstimateEqualToTruthIsZero) {
  const auto truths = generic_truths();
  const BroadRmse r = broad_rmse(make_trial(truths), truths);
  EXPECT_EQ(r.samples, truths.size());
  EXPECT_NEAR(r.total_deg, 0.0, 1e-5);
  EXPECT_NEAR(r.heading_deg, 0.0, 1e-5);
  EXPECT_NEAR(r.inclination_deg, 0.0, 1e-5);
}

TEST(BroadMetrics, SignAndScaleOfTheEstimateDoNotMatter) {
  const auto truths = generic_truths();
  auto estimates = with_earth_error(truths, about({0, 0, 1}, 10));
  for (auto& q : estimates) q *= -2.5;
  const BroadRmse r = broad_rmse(make_trial(truths), estimates);
  EXPECT_NEAR(r.total_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.heading_deg, 10.0, 1e-9);
}

TEST(BroadMetrics, HeadingOffsetAboutEarthZ) {
  const auto truths = generic_truths();
  const BroadRmse r = broad_rmse(make_trial(truths), with_earth_error(truths, about({0, 0, 1}, 10)));
  EXPECT_NEAR(r.total_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.heading_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.inclination_deg, 0.0, 1e-6);
}

TEST(BroadMetrics, TiltAboutEarthX) {
  const auto truths = generic_truths();
  const BroadRmse r = broad_rmse(make_trial(truths), with_earth_error(truths, about({1, 0, 0}, 5)));
  EXPECT_NEAR(r.total_deg, 5.0, 1e-9);
  EXPECT_NEAR(r.heading_deg, 0.0, 1e-6);
  EXPECT_NEAR(r.inclination_deg, 5.0, 1e-9);
}

TEST(BroadMetrics, ErrorIsTakenInTheEarthFrame) {
  // Sensor x pointing up (truth: 90° about earth y): a turn about sensor x is a turn about earth z, so
  // it is pure heading, while a turn about sensor z is a tilt about earth x.
  const Quat truth = about({0, 1, 0}, -90);
  const BroadRmse heading =
      broad_rmse(make_trial({truth}), std::vector<Quat>{mul(truth, about({1, 0, 0}, 10))});
  EXPECT_NEAR(heading.heading_deg, 10.0, 1e-9);
  EXPECT_NEAR(heading.inclination_deg, 0.0, 1e-6);
  const BroadRmse tilt = broad_rmse(make_trial({truth}), std::vector<Quat>{mul(truth, about({0, 0, 1}, 10))});
  EXPECT_NEAR(tilt.heading_deg, 0.0, 1e-6);
  EXPECT_NEAR(tilt.inclination_deg, 10.0, 1e-9);
}

TEST(BroadMetrics, IsARootMeanSquareNotAMean) {
  const std::vector<Quat> truths{Quat(1, 0, 0, 0), Quat(1, 0, 0, 0)};
  const std::vector<Quat> estimates{about({0, 0, 1}, 10), about({0, 0, 1}, 20)};
  const BroadRmse r = broad_rmse(make_trial(truths), estimates);
  EXPECT_NEAR(r.heading_deg, std::sqrt((100.0 + 400.0) / 2.0), 1e-9);
}

TEST(BroadMetrics, SkipsRestAndMissingTruth) {
  const Quat nan_q(kNaN, kNaN, kNaN, kNaN);
  const Quat id(1, 0, 0, 0);
  const std::vector<Quat> truths{id, nan_q, id, id, nan_q};
  const std::vector<bool> movement{true, true, false, true, false};
  // The rows that must be skipped carry a 90° error; the counted ones a 10° heading error.
  const std::vector<Quat> estimates{about({0, 0, 1}, 10), about({1, 0, 0}, 90), about({1, 0, 0}, 90),
                                    about({0, 0, 1}, 10), about({1, 0, 0}, 90)};
  const BroadRmse r = broad_rmse(make_trial(truths, movement), estimates);
  EXPECT_EQ(r.samples, 2U);
  EXPECT_NEAR(r.total_deg, 10.0, 1e-9);
  EXPECT_NEAR(r.inclination_deg, 0.0, 1e-6);
}

TEST(BroadMetrics, NoQualifyingSampleIsInvalid) {
  const Quat id(1, 0, 0, 0);
  const BroadRmse r = broad_rmse(make_trial({id, id}, {false, false}), std::vector<Quat>{id, id});
  EXPECT_FALSE(r.valid());
  EXPECT_TRUE(std::isnan(r.total_deg));
}

TEST(BroadMetrics, CountMismatchThrows) {
  const Quat id(1, 0, 0, 0);
  EXPECT_THROW(broad_rmse(make_trial({id, id}), std::vector<Quat>{id}), std::invalid_argument);
}

TEST(BroadMetrics, MeanIsOverValidTrials) {
  const std::vector<BroadRmse> trials{{1.0, 2.0, 3.0, 10}, {}, {3.0, 4.0, 5.0, 30}};
  const BroadRmse m = mean_rmse(trials);
  EXPECT_DOUBLE_EQ(m.total_deg, 2.0);
  EXPECT_DOUBLE_EQ(m.heading_deg, 3.0);
  EXPECT_DOUBLE_EQ(m.inclination_deg, 4.0);
  EXPECT_EQ(m.samples, 40U);
  EXPECT_FALSE(mean_rmse(std::vector<BroadRmse>{{}, {}}).valid());
}

}  // namespace
}  // namespace mocap::clients
