// SPDX-License-Identifier: MIT
#include "mocap/filters/robust_two_stage_ekf.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "mocap/filters/attitude_bias_covariance.hpp"
#include "mocap/filters/decoupled_correction.hpp"
#include "mocap/filters/ekf_models.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/sample_step.hpp"
#include "mocap/filters/vector_observations.hpp"

namespace mocap::filters {

namespace {
using P = RobustTwoStageEkfParams;

constexpr auto kFields = [] {
  constexpr std::array<ParamField<P>, 18> extra{{
      {"decoupling", "literal (eqs. 21/26) or geometric (earth-frame rotations)", &P::decoupling},
      {"exact_transition", "closed-form exp(dt/2 Omega) instead of first order", &P::exact_transition},
      {"gyro_bias_noise", "bias random walk (rad/s/sqrt(s)); 0 freezes the bias", &P::gyro_bias_noise},
      {"initial_bias_sigma", "bias sigma after initialisation (rad/s)", &P::initial_bias_sigma},
      {"accel_filter_tau", "accelerometer low-pass in the inertial frame (s); 0 = raw", &P::accel_filter_tau},
      {"accel_gate", "skip stage 1 while |norm(a)-g| exceeds it (m/s^2); 0 = no gate", &P::accel_gate},
      {"accel_recovery_time", "a gate closed this long opens anyway (s)", &P::accel_recovery_time},
      {"rest_detection", "learn the gyro bias at rest", &P::rest_detection},
      {"rest_gyro_threshold", "rate below which the sensor is still (rad/s)", &P::rest_gyro_threshold},
      {"rest_accel_threshold", "accel deviation below which it is still (m/s^2)", &P::rest_accel_threshold},
      {"rest_time", "stillness needed for rest (s)", &P::rest_time},
      {"rest_bias_noise", "sigma of the zero-rate measurement at rest (rad/s)", &P::rest_bias_noise},
      {"scalar_heading", "stage 2 measures heading only, not the paper's 3-vector", &P::scalar_heading},
      {"use_mag", "false: 6D, no magnetometer", &P::use_mag},
      {"mag_rejection", "skip stage 2 while the field is disturbed", &P::mag_rejection},
      {"mag_norm_tolerance", "relative norm deviation that rejects", &P::mag_norm_tolerance},
      {"mag_dip_tolerance", "dip deviation that rejects (rad)", &P::mag_dip_tolerance},
      {"mag_recovery_time", "a new steady field is accepted after (s)", &P::mag_recovery_time},
  }};
  std::array<ParamField<P>, 7 + extra.size()> fields{};
  const auto noise = ekf_noise_fields<P>();
  std::copy(noise.begin(), noise.end(), fields.begin());
  std::copy(extra.begin(), extra.end(), fields.begin() + noise.size());
  return fields;
}();

/// Dip angle (rad, positive below the horizon) of a field direction seen at orientation q.
double dip_angle(const Quat& q_StoE, const Eigen::Vector3d& mag_unit_S, const Eigen::Vector3d& up_E) {
  return -std::asin(std::clamp(rotate(q_StoE, mag_unit_S).dot(up_E), -1.0, 1.0));
}

bool close_to(const MagFieldReference& ref, double norm, double dip, const P& p) {
  return std::abs(norm - ref.norm) <= p.mag_norm_tolerance * ref.norm &&
         std::abs(dip - ref.dip) <= p.mag_dip_tolerance;
}

void track(MagFieldReference& ref, double norm, double dip, double alpha) {
  ref.norm += alpha * (norm - ref.norm);
  ref.dip += alpha * (dip - ref.dip);
}
}  // namespace

RobustTwoStageEkfParams RobustTwoStageEkfParams::paper() {
  RobustTwoStageEkfParams p;
  p.exact_transition = false;
  p.gyro_bias_noise = 0.0;
  p.initial_bias_sigma = 0.0;
  p.accel_filter_tau = 0.0;
  p.accel_gate = 0.0;
  p.rest_detection = false;
  p.mag_rejection = false;
  p.scalar_heading = false;
  return p;
}

std::span<const ParamField<P>> RobustTwoStageEkfParams::fields() { return kFields; }

std::vector<ParamError> RobustTwoStageEkfParams::validate() const {
  std::vector<ParamError> errors;
  require_non_negative(*this, fields(), errors);
  validate_into(errors);
  if (rest_detection && rest_bias_noise == 0.0) errors.push_back({"rest_bias_noise", "must be > 0"});
  if (mag_rejection && mag_recovery_time == 0.0) errors.push_back({"mag_recovery_time", "must be > 0"});
  return errors;
}

RobustTwoStageEkf::RobustTwoStageEkf(const RobustTwoStageEkfParams& params)
    : params_(params), up_E_(up_axis(params.earth_frame)) {}

void RobustTwoStageEkf::update(const ImuSample& sample) {
  diag_ = {};
  const SampleStep step = SampleStep::decide(state_.initialised, state_.last_stamp_ns, sample);
  diag_.skipped = step.kind == SampleStep::Kind::kSkip;
  if (diag_.skipped) return;
  if (step.kind == SampleStep::Kind::kInitialise) {
    initialise(sample);
    state_.last_stamp_ns = sample.stamp_ns;
    return;
  }
  state_.last_stamp_ns = sample.stamp_ns;
  diag_.dt = step.dt;
  predict(sample.gyr_S, step.dt);
  if (params_.rest_detection) {
    detect_rest(sample, step.dt);
    if (diag_.at_rest) correct_rest(sample.gyr_S);
  }
  if (has_accel(sample)) correct_accel(sample.acc_S, step.dt);
  if (params_.use_mag && sample.has_mag()) {
    if (accept_mag(sample.mag_S, step.dt)) {
      correct_mag(sample.mag_S);
    } else {
      diag_.mag_rejected = true;
    }
  }
}

void RobustTwoStageEkf::initialise(const ImuSample& sample) {
  const Eigen::Vector3d mag_S = params_.use_mag ? sample.mag_S : Eigen::Vector3d::Constant(NAN);
  state_ = {};
  state_.q_StoE = orientation_from_vectors(sample.acc_S, mag_S, params_.earth_frame);
  state_.P.setZero();
  state_.P.topLeftCorner<4, 4>().diagonal().setConstant(params_.initial_covariance);
  state_.P.bottomRightCorner<3, 3>().diagonal().setConstant(params_.initial_bias_sigma *
                                                            params_.initial_bias_sigma);
  state_.q_StoI = state_.q_StoE;
  state_.acc_rest_mean_S = sample.acc_S;
  state_.initialised = true;
}

void RobustTwoStageEkf::predict(const Eigen::Vector3d& gyr_S, double dt) {
  Quat& q = state_.q_StoE;
  const Eigen::Vector3d w = gyr_S - state_.gyr_bias_S;
  const Eigen::Matrix4d a = params_.exact_transition ? transition_exact(w, dt) : transition(w, dt);
  const Eigen::Matrix<double, 4, 3> g = (0.5 * dt) * xi_matrix(q);  // ∂(A q)/∂ω = −∂(A q)/∂b
  predict_attitude_bias_covariance(state_.P, a, g, params_.gyro_noise * params_.gyro_noise,  // eq. 15
                                   params_.gyro_bias_noise * params_.gyro_bias_noise * dt);
  q = (a * q).normalized();
  state_.q_StoI = (a * state_.q_StoI).normalized();
}

void RobustTwoStageEkf::detect_rest(const ImuSample& sample, double dt) {
  Eigen::Vector3d& mean = state_.acc_rest_mean_S;
  // The mean settles within about a quarter of rest_time, so a rest is seen about rest_time after it begins.
  mean += std::min(1.0, 4.0 * dt / params_.rest_time) * (sample.acc_S - mean);
  const bool still = (sample.gyr_S - state_.gyr_bias_S).norm() < params_.rest_gyro_threshold &&
                     (sample.acc_S - mean).norm() < params_.rest_accel_threshold;
  state_.rest_duration = still ? state_.rest_duration + dt : 0.0;
  diag_.at_rest = state_.rest_duration >= params_.rest_time;
}

void RobustTwoStageEkf::correct_rest(const Eigen::Vector3d& gyr_S) {
  // At rest the gyro measures its bias: a direct measurement of the bias states.
  const Vec7 dx = update_from_bias(state_.P, params_.rest_bias_noise * params_.rest_bias_noise,
                                   Eigen::Vector3d(gyr_S - state_.gyr_bias_S));
  state_.gyr_bias_S += dx.tail<3>();
}

Eigen::Vector3d RobustTwoStageEkf::filtered_accel(const Eigen::Vector3d& acc_S, double dt) {
  if (params_.accel_filter_tau <= 0.0) return acc_S;
  if (!acc_lp_ || std::abs(dt - acc_lp_dt_) > 1e-3 * dt) {
    acc_lp_.emplace(params_.accel_filter_tau, dt);
    acc_lp_dt_ = dt;
  }
  const Eigen::Vector3d acc_I = rotate(state_.q_StoI, acc_S);
  if (!state_.acc_lp_primed) {
    state_.acc_I_lp = acc_lp_->steady(acc_I);
    state_.acc_lp_primed = true;
  }
  const Eigen::Vector3d acc_I_filtered = acc_lp_->step(acc_I, state_.acc_I_lp);
  return rotation_matrix(state_.q_StoI).transpose() * acc_I_filtered;
}

void RobustTwoStageEkf::correct_accel(const Eigen::Vector3d& acc_S, double dt) {
  const Eigen::Vector3d a = filtered_accel(acc_S, dt);
  const double norm = a.norm();
  if (!(norm > 0.0)) return;
  if (params_.accel_gate > 0.0 && std::abs(norm - params_.gravity) > params_.accel_gate) {
    state_.accel_gated_duration += dt;
    if (state_.accel_gated_duration < params_.accel_recovery_time) {
      diag_.accel_gated = true;
      return;
    }
  } else {
    state_.accel_gated_duration = 0.0;
  }
  const double r1 = params_.accel_variance(norm);  // eq. 16
  Quat& q = state_.q_StoE;
  const Eigen::Vector3d residual = a / norm - h_vector(q, up_E_);
  const Vec7 dx = update_from_attitude<3>(state_.P, h_vector_jacobian(q, up_E_), r1, residual);
  q = apply_decoupled_correction(q, dx.head<4>(), params_.decoupling, CorrectionPart::kTilt);
  const Eigen::Vector3d up_S = rotation_matrix(q).transpose() * up_E_;
  state_.gyr_bias_S += dx.tail<3>() - up_S * up_S.dot(dx.tail<3>());
  diag_.accel_used = true;
  diag_.r1_trace = 3.0 * r1;
}

bool RobustTwoStageEkf::accept_mag(const Eigen::Vector3d& mag_S, double dt) {
  if (!params_.mag_rejection) return true;
  const double norm = mag_S.norm();
  const double dip = dip_angle(state_.q_StoE, mag_S / norm, up_E_);
  auto& ref = state_.mag_reference;
  if (!ref) {
    ref = MagFieldReference{norm, dip};
    return true;
  }
  const double alpha = std::min(1.0, dt / params_.mag_recovery_time);
  if (close_to(*ref, norm, dip, params_)) {
    track(*ref, norm, dip, alpha);
    state_.mag_candidate_duration = 0.0;
    return true;
  }
  // A disturbance that holds still long enough is the new field (a magnet that stays where it is).
  if (state_.mag_candidate_duration > 0.0 && close_to(state_.mag_candidate, norm, dip, params_)) {
    track(state_.mag_candidate, norm, dip, alpha);
    state_.mag_candidate_duration += dt;
  } else {
    state_.mag_candidate = {norm, dip};
    state_.mag_candidate_duration = dt;
  }
  if (state_.mag_candidate_duration >= params_.mag_recovery_time) {
    ref = state_.mag_candidate;
    state_.mag_candidate_duration = 0.0;
    return true;
  }
  return false;
}

void RobustTwoStageEkf::correct_mag(const Eigen::Vector3d& mag_S) {
  const Eigen::Vector3d m_S = mag_S.normalized();
  Quat& q = state_.q_StoE;
  const double r2 = params_.mag_noise * params_.mag_noise;
  Vec7 dx;
  if (!params_.scalar_heading) {
    const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
    dx = update_from_attitude<3>(state_.P, h_vector_jacobian(q, m_E), r2,
                                 Eigen::Vector3d(m_S - h_vector(q, m_E)));
    diag_.r2_trace = 3.0 * r2;
  } else {
    // A scalar heading observation leaves the tilt covariance alone (see scalar_heading).
    const Eigen::Vector3d b_E = rotate(q, m_S);
    const Eigen::Vector3d north = north_axis(params_.earth_frame);
    const double horizontal = (b_E - b_E.dot(up_E_) * up_E_).norm();
    if (horizontal < 0.05) return;  // a field within 3° of vertical says nothing about heading
    const double heading_error = std::atan2(north.cross(b_E).dot(up_E_), north.dot(b_E));
    // ∂(heading)/∂q: the unit rotation about the earth's up moves q along u = ½ [0, up] ⊗ q, |u|² = ¼.
    const Eigen::Vector4d u = 0.5 * quat_mul<double>(Eigen::Vector4d(0.0, up_E_(0), up_E_(1), up_E_(2)), q);
    // σ_m per component of the unit field becomes σ_m / |horizontal part| in heading.
    const double r_heading = r2 / (horizontal * horizontal);
    dx = update_from_attitude<1>(state_.P, Eigen::Matrix<double, 1, 4>(4.0 * u.transpose()), r_heading,
                                 Eigen::Matrix<double, 1, 1>(-heading_error));
    diag_.r2_trace = r_heading;
  }
  q = apply_decoupled_correction(q, dx.head<4>(), params_.decoupling, CorrectionPart::kHeading);
  const Eigen::Vector3d up_S = rotation_matrix(q).transpose() * up_E_;
  state_.gyr_bias_S += up_S * up_S.dot(dx.tail<3>());
  diag_.mag_used = true;
}

}  // namespace mocap::filters
