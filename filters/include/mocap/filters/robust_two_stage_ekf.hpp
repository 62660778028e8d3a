// SPDX-License-Identifier: MIT
// The two-stage EKF with what real sensors need and the paper leaves out (filters/README.md, "Beyond the
// paper"): gyro bias in the state (a 7-state EKF), a start-up phase, rest detection, an accelerometer
// low-pass in an almost inertial frame, an acceleration gate with recovery, and magnetic disturbance
// rejection. The two stages stay: stage 1 corrects tilt from the accelerometer, stage 2 heading from the
// magnetometer. Each addition has a switch, so that RobustTwoStageEkfParams::paper() is TwoStageEkf again.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mocap/filters/ekf_noise_params.hpp"
#include "mocap/filters/filter_diagnostics.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/filters/low_pass.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/filters/rest_detector.hpp"

namespace mocap::filters {

struct RobustTwoStageEkfParams : EkfNoiseParams {
  /// The noise defaults this filter was tuned with on BROAD (docs/results/2026-12-accuracy-broad.md): one set
  /// for all trials. k_a = 0: on BROAD the adaptive R₁ of eq. 16 only hurts once the accelerometer is
  /// low-passed.
  RobustTwoStageEkfParams() {
    gyro_noise = 0.025;
    accel_noise = 0.03;
    k_a = 0.0;
    mag_noise = 0.3;
  }

  Decoupling decoupling = Decoupling::kGeometric;  ///< literal eqs. 21/26 or earth-frame rotations
  bool exact_transition = true;  ///< closed-form exp(dt/2·Ω) instead of eq. 13's first order
  /// σ_s, relative gyro error (scale factor, axis misalignment): Q grows with the rate, σ_ω² + σ_s²‖ω‖²
  double gyro_scale_noise = 0.003;
  /// s the gyro's readings lag the sample interval they end (a sensor's internal filter, or its clock
  /// against the stamps): the predict extrapolates the rate over it from the last two readings. 0: each
  /// reading is the mean rate over the interval before its stamp (eq. 13).
  double gyro_delay = 0.0;
  /// Rotation compensation (strapdown's ½ Δθ × Δv term): the accelerometer and magnetometer readings are
  /// turned back by half the sample's gyro turn before they are used. The predict turns by each gyro
  /// reading over the interval before its stamp, so the orientation at the stamp is half a turn past the
  /// interval's middle, which is where readings that are means (or increments) over the interval stand, as
  /// an IMU that averages or integrates internally delivers them. Used at the stamp's orientation instead,
  /// they are half a turn late, which during fast turns rectifies linear acceleration into tilt. For
  /// readings taken at the stamp's instant (the filters' test simulator) it is half a turn off: false there.
  bool rotation_compensation = true;
  double gyro_bias_noise = 6e-5;  ///< σ_b, bias random walk (rad/s/√s); 0 with initial_bias_sigma 0: off
  double initial_bias_sigma = 0.01;  ///< σ of the bias after initialisation (rad/s)
  /// Longest start-up phase, s after the first sample (VQF's and Fusion's initialisation phase); it ends
  /// earlier at the first rest, which measures the bias. Starting up, stage 1 measures the raw
  /// accelerometer, whose tilt is current, and neither stage moves the bias, so that what the first
  /// seconds get wrong is not learned as a bias. 0: no start-up phase.
  double init_time = 3.0;
  /// Stage 1 measures the accelerometer low-passed with this time constant (s) in a gyro-propagated,
  /// almost inertial frame, where gravity stands still and linear acceleration averages out; 0 = raw.
  double accel_filter_tau = 2.0;
  double accel_gate = 0.0;  ///< m/s²: skip stage 1 while |‖a‖ − g| exceeds it; 0 = no gate
  /// rad/s: skip stage 1 while the rate exceeds it too; 0 = no such gate. Beside accel_gate on a raw
  /// accelerometer it lets only a standing sensor correct the tilt: a swinging foot's specific force passes
  /// through 1 g on its way, its rate does not drop to nothing.
  double accel_gate_rate = 0.0;
  double accel_recovery_time = 2.0;  ///< s: a gate closed this long opens anyway, so tilt is never starved
  bool rest_detection = true;    ///< learn the bias from the gyro while the sensor is at rest (VQF's test)
  double rest_filter_tau = 0.5;  ///< s: time constant of the gyro and accelerometer means rest compares with
  /// rad/s: still while the gyro stays this close to its mean, and the mean (the bias) is below it
  double rest_gyro_threshold = 0.035;
  double rest_accel_threshold = 0.5;  ///< m/s²: still while the accelerometer stays this close to its mean
  double rest_time = 1.5;             ///< s of stillness before "at rest"
  double rest_bias_noise = 0.01;      ///< σ of the mean gyro as a measurement of the bias at rest (rad/s)
  /// Stage 2 as a scalar heading measurement. The paper's 3-vector residual has no tilt part (m_E is built
  /// from the measurement) yet its update shrinks P's tilt variance, pinning tilt against stage 1.
  bool scalar_heading = true;
  bool use_mag = true;              ///< false: 6D, heading from the gyro alone
  bool mag_rejection = true;        ///< skip stage 2 while norm or dip leave their learned values
  double mag_norm_tolerance = 0.1;  ///< relative deviation of ‖m‖ from the reference that rejects
  double mag_dip_tolerance = 0.17;  ///< rad: deviation of the dip angle that rejects
  double mag_recovery_time = 20.0;  ///< s: a new field steady this long becomes the reference

  /// Every addition switched off and first-order transition: the paper's filter.
  static RobustTwoStageEkfParams paper();
  static std::span<const ParamField<RobustTwoStageEkfParams>> fields();
  [[nodiscard]] std::vector<ParamError> validate() const;
};

/// Learned magnetic field: norm and dip (rad) while undisturbed.
struct MagFieldReference {
  double norm = 0.0;
  double dip = 0.0;
};

struct RobustTwoStageEkfState {
  Quat q_StoE{1.0, 0.0, 0.0, 0.0};                       ///< [w x y z]; v_E = q ⊗ v_S ⊗ q*
  Eigen::Vector3d gyr_bias_S = Eigen::Vector3d::Zero();  ///< estimated gyro bias (rad/s)
  Eigen::Vector3d last_gyr_S =
      Eigen::Vector3d::Zero();  ///< the previous gyro reading (rad/s), for gyro_delay
  Eigen::Matrix<double, 7, 7> P = Eigen::Matrix<double, 7, 7>::Identity();  ///< covariance of [q; b]
  std::int64_t last_stamp_ns = 0;
  bool initialised = false;
  std::int64_t init_stamp_ns = 0;    ///< of the sample that initialised the filter
  bool started = false;              ///< the start-up phase is over (init_time passed, or a rest came)
  bool heading_initialised = false;  ///< a magnetometer sample has set the heading
  Quat q_StoI{1.0, 0.0, 0.0, 0.0};   ///< gyro-only integration: the almost inertial frame I
  LowPassState acc_I_lp;             ///< memory of the accelerometer low-pass in I
  bool acc_lp_primed = false;        ///< acc_I_lp holds the estimate's gravity from the low-pass's start
  RestDetectorState rest;
  double accel_gated_duration = 0.0;               ///< s stage 1 has been gated
  std::optional<MagFieldReference> mag_reference;  ///< learned while undisturbed
  MagFieldReference mag_candidate;                 ///< a disturbed field, tracked while it holds steady
  double mag_candidate_duration = 0.0;
  std::optional<std::int64_t> last_mag_stamp_ns;  ///< of the last magnetometer sample, for sparse ones
};

/// What one update did (FilterDiagnostics: what the filter believes, for a user diagnosing a segment; the
/// server publishes them, the filter never logs).
struct RobustTwoStageEkfDiagnostics : FilterDiagnostics {
  double dt = 0.0;          ///< s since the previous sample
  double r1_trace = 0.0;    ///< trace of stage 1's R₁ (eq. 16), 0 when stage 1 did not run
  double r2_trace = 0.0;    ///< stage 2's R₂ trace (scalar mode: heading variance), 0 when it did not run
  bool accel_used = false;  ///< stage 1 corrected the tilt
  bool mag_used = false;    ///< stage 2 corrected (or, at the first field sample, set) the heading
  bool skipped = false;     ///< the sample was not used (no accelerometer yet, or stamp not increasing)
};

class RobustTwoStageEkf {
 public:
  explicit RobustTwoStageEkf(const RobustTwoStageEkfParams& params = {});

  void update(const ImuSample& sample);

  [[nodiscard]] const RobustTwoStageEkfState& state() const { return state_; }
  void set_state(const RobustTwoStageEkfState& state) { state_ = state; }
  void reset() { state_ = {}; }
  /// Not initialised yet, or still in the start-up phase (init_time).
  [[nodiscard]] bool initialising() const { return !state_.started; }
  [[nodiscard]] const RobustTwoStageEkfDiagnostics& diagnostics() const { return diag_; }
  [[nodiscard]] const RobustTwoStageEkfParams& params() const { return params_; }

 private:
  void initialise(const ImuSample& sample);
  /// Propagates by the bias-corrected rate w (rad/s) over dt.
  void predict(const Eigen::Vector3d& w, double dt);
  Eigen::Vector3d filtered_accel(const Eigen::Vector3d& acc_S, double dt);
  void correct_rest();
  /// Stage 1 from the accelerometer; w: the rate without the bias, for accel_gate_rate.
  void correct_accel(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& w, double dt);
  bool accept_mag(const Eigen::Vector3d& b_E, double norm, double dt);
  /// Stage 2 from the unit field m_S, seen in the earth frame as b_E.
  void correct_mag(const Eigen::Vector3d& m_S, const Eigen::Vector3d& b_E);
  void set_heading_from(const Eigen::Vector3d& b_E);
  void fill_diagnostics();

  RobustTwoStageEkfParams params_;
  Eigen::Vector3d up_E_;
  Eigen::Vector3d north_E_;
  LowPassAtRate acc_lp_;
  RestDetector rest_detector_;
  RobustTwoStageEkfState state_;
  RobustTwoStageEkfDiagnostics diag_;
};

}  // namespace mocap::filters
