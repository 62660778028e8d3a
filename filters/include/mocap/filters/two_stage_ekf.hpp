// SPDX-License-Identifier: MIT
// The two-stage EKF of Wang, Wang & Zhu, "Attitude Estimation Based on Modified Two-stage EKF"
// (see filters/README.md for the reading of its equations and where this code deviates).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/filters/ekf_noise_params.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/filters/param_field.hpp"

namespace mocap::filters {

/// Tuning of TwoStageEkf. Field names are the YAML keys under `filter:` and the names `--set` takes.
struct TwoStageEkfParams : EkfNoiseParams {
  Decoupling decoupling = Decoupling::kGeometric;  ///< literal eqs. 21/26 or earth-frame rotations

  /// The paper's filter with every addition of ours switched off (today: the defaults).
  static TwoStageEkfParams paper() { return {}; }
  /// The fields by name, for set_param / get_param.
  static std::span<const ParamField<TwoStageEkfParams>> fields();
  /// Errors for out-of-range values (negative noise, ...), by field name.
  [[nodiscard]] std::vector<ParamError> validate() const;
};

/// Everything that changes per sample. Copyable: set_state() of a snapshot continues identically.
struct TwoStageEkfState {
  Quat q_StoE{1.0, 0.0, 0.0, 0.0};                  ///< [w x y z]; v_E = q ⊗ v_S ⊗ q*
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();  ///< covariance of q
  std::int64_t last_stamp_ns = 0;                   ///< stamp of the last sample used
  bool initialised = false;  ///< false until a sample with a usable accelerometer arrived
};

/// Facts about the last update that the server turns into logs and status; the filter never logs.
struct TwoStageEkfDiagnostics {
  double dt = 0.0;          ///< s, time since the previous sample
  double r1_trace = 0.0;    ///< trace of R₁ used by stage 1 (eq. 16)
  double r2_trace = 0.0;    ///< trace of R₂ used by stage 2
  bool accel_used = false;  ///< stage 1 ran
  bool mag_used = false;    ///< stage 2 ran
  bool skipped = false;     ///< the sample was not used: stamp not after the last one
};

class TwoStageEkf {
 public:
  explicit TwoStageEkf(const TwoStageEkfParams& params = {});

  /// Predict with dt from the stamps, stage 1, and stage 2 when the sample has a magnetometer. The
  /// first usable sample initialises the orientation from accelerometer (and magnetometer) instead.
  /// A sample whose stamp is not after the previous one is skipped (diagnostics().skipped).
  void update(const ImuSample& sample);

  /// Propagates q and P with the gyro over dt seconds (eqs. 13, 15).
  void predict(const Eigen::Vector3d& gyr_S, double dt);
  /// Stage 1 (eqs. 16–21, 23): corrects roll and pitch from the accelerometer.
  void correct_accel(const Eigen::Vector3d& acc_S);
  /// Stage 2 (eqs. 22, 24–27): corrects yaw from the magnetometer.
  void correct_mag(const Eigen::Vector3d& mag_S);
  /// Sets q from one accelerometer (and, when finite, magnetometer) sample and resets P.
  void initialise(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S);

  [[nodiscard]] const TwoStageEkfState& state() const { return state_; }
  void set_state(const TwoStageEkfState& state) { state_ = state; }
  void reset() { state_ = {}; }
  [[nodiscard]] const TwoStageEkfDiagnostics& diagnostics() const { return diag_; }
  [[nodiscard]] const TwoStageEkfParams& params() const { return params_; }

 private:
  TwoStageEkfParams params_;
  Eigen::Vector3d up_E_;
  Eigen::Vector3d north_E_;
  Eigen::Matrix4d P0_;
  TwoStageEkfState state_;
  TwoStageEkfDiagnostics diag_;
};

}  // namespace mocap::filters
