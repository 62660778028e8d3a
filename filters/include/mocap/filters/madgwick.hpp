// SPDX-License-Identifier: MIT
// Complementary baseline: the gradient-descent orientation filter of S. Madgwick, "An efficient
// orientation filter for inertial and inertial/magnetic sensor arrays" (2010), written from the report's
// equations in this project's conventions (any earth frame, the same h(q) as the EKFs).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/filters/param_field.hpp"

namespace mocap::filters {

struct MadgwickParams {
  /// Gradient step (rad/s): how fast accelerometer and magnetometer pull q (eq. 33). 0.07 is the best single
  /// value over the 12 BROAD development trials (tools/accuracy_tables.sh).
  double beta = 0.07;
  EarthFrame earth_frame = EarthFrame::kEnu;

  static std::span<const ParamField<MadgwickParams>> fields();
  [[nodiscard]] std::vector<ParamError> validate() const;
};

struct MadgwickState {
  Quat q_StoE{1.0, 0.0, 0.0, 0.0};
  std::int64_t last_stamp_ns = 0;
  bool initialised = false;
};

class Madgwick {
 public:
  explicit Madgwick(const MadgwickParams& params = {});

  /// q̇ = ½ q ⊗ ω − β ∇f/‖∇f‖, integrated over dt; f stacks the accelerometer and magnetometer errors.
  void update(const ImuSample& sample);

  [[nodiscard]] const MadgwickState& state() const { return state_; }
  void set_state(const MadgwickState& state) { state_ = state; }
  void reset() { state_ = {}; }

 private:
  MadgwickParams params_;
  Eigen::Vector3d up_E_;
  MadgwickState state_;
};

}  // namespace mocap::filters
