// SPDX-License-Identifier: MIT
// A literal, slow, dense transcription of the paper's two-stage EKF (eqs. 13–27) in the ENU frame, with
// the observation models and Jacobians written out from the printed h₁ and from C(q)ᵀ m_E by hand. It
// exists only to be compared with the optimised TwoStageEkf in literal decoupling mode.
#pragma once

#include <Eigen/Dense>

namespace mocap::reference {

struct ReferenceParams {
  double gyro_noise = 0.0;   ///< σ_ω
  double accel_noise = 0.0;  ///< σ_a
  double k_a = 0.0;
  double mag_noise = 0.0;  ///< σ_m
  double gravity = 0.0;
};

class TwoStageEkfReference {
 public:
  TwoStageEkfReference(const ReferenceParams& params, const Eigen::VectorXd& q0, const Eigen::MatrixXd& P0);

  /// Eqs. 13 and 15, then stage 1 (16–21, 23) and, for a finite magnetometer, stage 2 (22, 24–27).
  void step(const Eigen::Vector3d& gyr, const Eigen::Vector3d& acc, const Eigen::Vector3d& mag, double dt);

  [[nodiscard]] const Eigen::VectorXd& q() const { return q_; }
  [[nodiscard]] const Eigen::MatrixXd& P() const { return P_; }

 private:
  ReferenceParams params_;
  Eigen::VectorXd q_;
  Eigen::MatrixXd P_;
};

}  // namespace mocap::reference
