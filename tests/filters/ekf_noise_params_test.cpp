// SPDX-License-Identifier: MIT
// R₁ of eq. 16 (with the |·| the paper omits) and the cross-field rules of the shared EKF noise parameters.
#include "mocap/filters/ekf_noise_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace mocap::filters {
namespace {

constexpr double kG = kStandardGravity;

TEST(AccelVariance, IsPositiveForAnyAccelerometerNorm) {
  for (double k_a : {0.0, 0.1, 1.0, 10.0}) {
    for (double accel_noise : {1e-3, 0.05, 1.0}) {
      EkfNoiseParams p;
      p.k_a = k_a;
      p.accel_noise = accel_noise;
      p.gravity = kG;
      for (double norm : {0.0, 0.5 * kG, kG, 5.0 * kG, 1e12}) {
        const double r1 = p.accel_variance(norm);
        EXPECT_GT(r1, 0.0) << "k_a " << k_a << " accel_noise " << accel_noise << " norm " << norm;
        EXPECT_TRUE(std::isfinite(r1));
        // Written out independently: k_a·|‖a‖ − g| + σ_a².
        const double distance = norm > kG ? norm - kG : kG - norm;
        EXPECT_NEAR(r1, k_a * distance + accel_noise * accel_noise, 1e-12 * (1.0 + r1));
      }
    }
  }
}

TEST(AccelVariance, IsTheNoiseFloorAtGravityAndSymmetricAroundIt) {
  EkfNoiseParams p;
  p.k_a = 2.0;
  p.accel_noise = 0.1;
  p.gravity = kG;
  EXPECT_DOUBLE_EQ(p.accel_variance(kG), 0.01);
  EXPECT_DOUBLE_EQ(p.accel_variance(kG - 3.0), p.accel_variance(kG + 3.0));
  EXPECT_DOUBLE_EQ(p.accel_variance(kG + 3.0), 6.01);
  // Free fall: the full weight of g.
  EXPECT_DOUBLE_EQ(p.accel_variance(0.0), 2.0 * kG + 0.01);
}

bool has_error_for(const std::vector<ParamError>& errors, const std::string& field) {
  for (const ParamError& e : errors) {
    if (e.field == field) return true;
  }
  return false;
}

TEST(EkfNoiseParamsValidate, DefaultsAreValid) {
  std::vector<ParamError> errors;
  EkfNoiseParams{}.validate_into(errors);
  EXPECT_TRUE(errors.empty());
}

// The sign of each field is checked by each filter's Params::validate (orientation_filter_test);
// validate_into owns the rules that span fields or need a strict bound.
TEST(EkfNoiseParamsValidate, RejectsZeroMeasurementCovariances) {
  EkfNoiseParams p;
  p.accel_noise = 0.0;
  p.k_a = 0.0;
  std::vector<ParamError> errors;
  p.validate_into(errors);
  EXPECT_TRUE(has_error_for(errors, "accel_noise"));

  EkfNoiseParams q;
  q.mag_noise = 0.0;
  q.initial_covariance = 0.0;
  errors.clear();
  q.validate_into(errors);
  EXPECT_TRUE(has_error_for(errors, "mag_noise"));
  EXPECT_TRUE(has_error_for(errors, "initial_covariance"));
}

}  // namespace
}  // namespace mocap::filters
