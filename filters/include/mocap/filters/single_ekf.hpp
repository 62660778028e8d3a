// SPDX-License-Identifier: MIT
// The single quaternion EKF the paper compares against (Marins et al., IROS 2001 style): one update with
// the 6-dimensional observation [â; m̂] and a 6×4 observation matrix. Same noise model and adaptive R₁
// as TwoStageEkf, so that accuracy and cost compare like for like.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mocap/filters/ekf_noise_params.hpp"
#include "mocap/filters/imu_sample.hpp"

namespace mocap::filters {

struct SingleEkfParams : EkfNoiseParams {
  static std::span<const ParamField<SingleEkfParams>> fields();
  [[nodiscard]] std::vector<ParamError> validate() const;
};

struct SingleEkfState {
  Quat q_StoE{1.0, 0.0, 0.0, 0.0};                  ///< [w x y z]; v_E = q ⊗ v_S ⊗ q*
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();  ///< covariance of q
  std::int64_t last_stamp_ns = 0;
  bool initialised = false;
};

class SingleEkf {
 public:
  explicit SingleEkf(const SingleEkfParams& params = {});

  /// Predict, then one joint accelerometer + magnetometer correction (accelerometer only without mag).
  void update(const ImuSample& sample);
  void predict(const Eigen::Vector3d& gyr_S, double dt);
  /// The joint correction with the 6×4 H; a NaN magnetometer falls back to the 3×4 accelerometer part.
  void correct(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S);

  [[nodiscard]] const SingleEkfState& state() const { return state_; }
  void set_state(const SingleEkfState& state) { state_ = state; }
  void reset() { state_ = {}; }

 private:
  SingleEkfParams params_;
  Eigen::Vector3d up_E_;
  SingleEkfState state_;
};

}  // namespace mocap::filters
