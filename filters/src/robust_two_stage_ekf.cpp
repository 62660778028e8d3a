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
#include "mocap/filters/stamp.hpp"
#include "mocap/filters/vector_observations.hpp"

namespace mocap::filters {

namespace {
using P = RobustTwoStageEkfParams;

constexpr auto kFields = [] {
  constexpr std::array<ParamField<P>, 24> extra{{
      {"decoupling", "literal (eqs. 21/26) or geometric (earth-frame rotations)", &P::decoupling},
      {"exact_transition", "closed-form exp(dt/2 Omega) instead of first order", &P::exact_transition},
      {"gyro_scale_noise", "relative gyro error: Q grows with the rate (1)", &P::gyro_scale_noise},
      {"gyro_delay", "the gyro lags the interval its reading ends (s): extrapolated over", &P::gyro_delay},
      {"rotation_compensation", "accelerometer and magnetometer turned back half the sample's gyro turn",
       &P::rotation_compensation},
      {"gyro_bias_noise", "bias random walk (rad/s/sqrt(s)); 0 freezes the bias", &P::gyro_bias_noise},
      {"initial_bias_sigma", "bias sigma after initialisation (rad/s)", &P::initial_bias_sigma},
      {"init_time", "start-up phase: raw accelerometer, bias held (s); 0 = none", &P::init_time},
      {"accel_filter_tau", "accelerometer low-pass in the inertial frame (s); 0 = raw", &P::accel_filter_tau},
      {"accel_gate", "skip stage 1 while |norm(a)-g| exceeds it (m/s^2); 0 = no gate", &P::accel_gate},
      {"accel_gate_rate", "skip stage 1 while the rate exceeds it too (rad/s); 0 = no rate gate",
       &P::accel_gate_rate},
      {"accel_recovery_time", "a gate closed this long opens anyway (s)", &P::accel_recovery_time},
      {"rest_detection", "learn the gyro bias at rest", &P::rest_detection},
      {"rest_filter_tau", "time constant of the means rest compares with (s)", &P::rest_filter_tau},
      {"rest_gyro_threshold", "gyro deviation from its mean, and mean, below which still (rad/s)",
       &P::rest_gyro_threshold},
      {"rest_accel_threshold", "accel deviation from its mean below which still (m/s^2)",
       &P::rest_accel_threshold},
      {"rest_time", "stillness needed for rest (s)", &P::rest_time},
      {"rest_bias_noise", "sigma of the mean gyro as a bias measurement at rest (rad/s)",
       &P::rest_bias_noise},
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

/// a · b element by element. Eigen computes a 3-vector's dot as a pair and a single, and loading the pair
/// of a vector just computed element by element waits for both stores (no store-to-load forwarding): on the
/// path from the attitude to the bias and the next sample that costs more than the arithmetic.
double dot3(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a(0) * b(0) + a(1) * b(1) + a(2) * b(2);
}

/// Squared length of the horizontal part of a unit vector in earth coordinates: squared, because what
/// uses it compares it or divides by its square, and a square root on every sample would be wasted.
double horizontal_fraction_squared(const Eigen::Vector3d& v_E, const Eigen::Vector3d& up_E) {
  const Eigen::Vector3d horizontal_E = v_E - dot3(v_E, up_E) * up_E;
  return dot3(horizontal_E, horizontal_E);
}

/// A field within 3° of the vertical (a horizontal fraction below 0.05) says nothing about heading.
constexpr double kMinHorizontalFractionSquared = 0.05 * 0.05;

bool close_to(const MagFieldReference& ref, double norm, double dip, const P& p) {
  return std::abs(norm - ref.norm) <= p.mag_norm_tolerance * ref.norm &&
         std::abs(dip - ref.dip) <= p.mag_dip_tolerance;
}

void track(MagFieldReference& ref, double norm, double dip, double alpha) {
  ref.norm += alpha * (norm - ref.norm);
  ref.dip += alpha * (dip - ref.dip);
}

/// v turned by the small rotation vector phi (half a sample's gyro turn, a few degrees at most): Rodrigues'
/// formula to second order, without the sine and cosine of the exact form; its error, |phi|³/6, is 1.1e-5
/// rad at 0.04 rad (half the turn of 8 rad/s at 100 Hz).
Eigen::Vector3d turned(const Eigen::Vector3d& v, const Eigen::Vector3d& phi) {
  const Eigen::Vector3d phi_v = phi.cross(v);
  return v + phi_v + 0.5 * phi.cross(phi_v);
}

/// A q column by column: Eigen's matrix-vector product is a call GCC does not inline at -O2, and it lies
/// on the path from one sample's attitude to the next.
Quat transitioned(const Eigen::Matrix4d& a, const Quat& q) {
  Quat aq = a.col(0) * q(0) + a.col(1) * q(1);
  aq += a.col(2) * q(2) + a.col(3) * q(3);
  return aq;
}
}  // namespace

RobustTwoStageEkfParams RobustTwoStageEkfParams::paper() {
  RobustTwoStageEkfParams p;
  p.exact_transition = false;
  p.gyro_scale_noise = 0.0;
  p.gyro_bias_noise = 0.0;
  p.initial_bias_sigma = 0.0;
  p.init_time = 0.0;
  p.accel_filter_tau = 0.0;
  p.rotation_compensation = false;
  p.accel_gate = 0.0;
  p.accel_gate_rate = 0.0;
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
  if (rest_detection && rest_filter_tau == 0.0) errors.push_back({"rest_filter_tau", "must be > 0"});
  if (mag_rejection && mag_recovery_time == 0.0) errors.push_back({"mag_recovery_time", "must be > 0"});
  return errors;
}

RobustTwoStageEkf::RobustTwoStageEkf(const RobustTwoStageEkfParams& params)
    : params_(params),
      up_E_(up_axis(params.earth_frame)),
      north_E_(north_axis(params.earth_frame)),
      acc_lp_(params.accel_filter_tau),
      rest_detector_({params.rest_filter_tau, params.rest_gyro_threshold, params.rest_accel_threshold,
                      params.rest_time}) {}

void RobustTwoStageEkf::update(const ImuSample& sample) {
  diag_ = {};
  const SampleStep step = SampleStep::decide(state_.initialised, state_.last_stamp_ns, sample);
  diag_.skipped = step.kind == SampleStep::Kind::kSkip;
  if (step.kind == SampleStep::Kind::kInitialise) {
    initialise(sample);
    state_.last_stamp_ns = sample.stamp_ns;
  }
  if (step.kind != SampleStep::Kind::kPropagate) {
    fill_diagnostics();
    return;
  }
  state_.last_stamp_ns = sample.stamp_ns;
  diag_.dt = step.dt;
  // The rate over the interval, extrapolated over the gyro's lag from the last two readings; without a lag
  // the reading itself, and no division.
  const Eigen::Vector3d gyr_S = params_.gyro_delay > 0.0
                                    ? Eigen::Vector3d(sample.gyr_S + (params_.gyro_delay / step.dt) *
                                                                         (sample.gyr_S - state_.last_gyr_S))
                                    : sample.gyr_S;
  state_.last_gyr_S = sample.gyr_S;
  const Eigen::Vector3d w = gyr_S - state_.gyr_bias_S;
  // The rotation vector that takes the stamp's sensor frame back to the instant the gyro reading stands
  // for (rotation_compensation): half of the turn the predict integrates.
  const Eigen::Vector3d half_turn_S = (-0.5 * step.dt) * w;
  predict(w, step.dt);
  const bool accel = has_accel(sample);
  if (params_.rest_detection && accel) {
    diag_.at_rest = rest_detector_.update(state_.rest, sample.gyr_S, sample.acc_S, step.dt);
    if (diag_.at_rest) correct_rest();
  }
  if (!state_.started) {
    state_.started =
        diag_.at_rest || stamp_difference_s(sample.stamp_ns, state_.init_stamp_ns) >= params_.init_time;
  }
  const bool compensate = params_.rotation_compensation;
  if (accel) correct_accel(compensate ? turned(sample.acc_S, half_turn_S) : sample.acc_S, w, step.dt);
  if (params_.use_mag && sample.has_mag()) {
    const double norm = sample.mag_S.norm();
    // Turned before it is scaled to unit length, so that the turn does not wait for the norm's division.
    const Eigen::Vector3d m_S =
        (1.0 / norm) * (compensate ? turned(sample.mag_S, half_turn_S) : Eigen::Vector3d(sample.mag_S));
    const Eigen::Vector3d b_E = rotate(state_.q_StoE, m_S);
    // A sparse magnetometer (20 Hz beside a 100 Hz gyro) is timed by its own samples.
    const double dt_mag =
        state_.last_mag_stamp_ns ? stamp_difference_s(sample.stamp_ns, *state_.last_mag_stamp_ns) : step.dt;
    state_.last_mag_stamp_ns = sample.stamp_ns;
    if (accept_mag(b_E, norm, dt_mag)) {
      correct_mag(m_S, b_E);
    } else {
      diag_.mag_rejected = true;
    }
  }
  fill_diagnostics();
}

void RobustTwoStageEkf::initialise(const ImuSample& sample) {
  const bool mag = params_.use_mag && sample.has_mag();
  state_ = {};
  state_.q_StoE = orientation_from_vectors(sample.acc_S, mag ? sample.mag_S : Eigen::Vector3d::Constant(NAN),
                                           params_.earth_frame);
  state_.heading_initialised =
      mag && horizontal_fraction_squared(rotate(state_.q_StoE, Eigen::Vector3d(sample.mag_S.normalized())),
                                         up_E_) >= kMinHorizontalFractionSquared;
  state_.P.setZero();
  state_.P.topLeftCorner<4, 4>().diagonal().setConstant(params_.initial_covariance);
  state_.P.bottomRightCorner<3, 3>().diagonal().setConstant(params_.initial_bias_sigma *
                                                            params_.initial_bias_sigma);
  state_.q_StoI = state_.q_StoE;
  state_.initialised = true;
  state_.init_stamp_ns = sample.stamp_ns;
  state_.last_gyr_S = sample.gyr_S;
  if (mag) state_.last_mag_stamp_ns = sample.stamp_ns;
  state_.started = params_.init_time <= 0.0;
}

void RobustTwoStageEkf::predict(const Eigen::Vector3d& w, double dt) {
  Quat& q = state_.q_StoE;
  const Eigen::Matrix4d a = params_.exact_transition ? transition_exact(w, dt) : transition(w, dt);
  const Eigen::Matrix<double, 4, 3> g = (0.5 * dt) * xi_matrix(q);  // ∂(A q)/∂ω = −∂(A q)/∂b
  const double gyro_variance =  // eq. 15, with the rate-proportional error added
      params_.gyro_noise * params_.gyro_noise +
      params_.gyro_scale_noise * params_.gyro_scale_noise * w.squaredNorm();
  predict_attitude_bias_covariance(state_.P, a, g, gyro_variance,
                                   params_.gyro_bias_noise * params_.gyro_bias_noise * dt);
  if (params_.exact_transition) {
    q = renormalised(transitioned(a, q));
    state_.q_StoI = renormalised(transitioned(a, state_.q_StoI));
  } else {
    q = normalised(transitioned(a, q));  // eq. 3: eq. 13's first order lengthens q
    state_.q_StoI = normalised(transitioned(a, state_.q_StoI));
  }
}

void RobustTwoStageEkf::correct_rest() {
  // At rest the mean gyro measures its bias: a direct measurement of the bias states.
  const Vec7 dx = update_from_bias(state_.P, params_.rest_bias_noise * params_.rest_bias_noise,
                                   Eigen::Vector3d(state_.rest.gyr_mean_S - state_.gyr_bias_S));
  state_.gyr_bias_S += dx.tail<3>();
}

Eigen::Vector3d RobustTwoStageEkf::filtered_accel(const Eigen::Vector3d& acc_S, double dt) {
  if (params_.accel_filter_tau <= 0.0) return acc_S;
  const SecondOrderLowPass& lp = acc_lp_.at(dt);
  const Quat& q_StoI = state_.q_StoI;
  if (!state_.acc_lp_primed) {
    // The low-pass starts from the gravity the estimate already has (after the start-up phase, a
    // better one than any single sample), so that it continues the estimate instead of jumping.
    state_.acc_I_lp = lp.steady(params_.gravity * rotate(q_StoI, h_vector(state_.q_StoE, up_E_)));
    state_.acc_lp_primed = true;
  }
  return rotate_inverse(q_StoI, lp.step(rotate(q_StoI, acc_S), state_.acc_I_lp));
}

void RobustTwoStageEkf::correct_accel(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& w, double dt) {
  // Starting up, the raw accelerometer: its tilt is current, while the low-pass would hold the first
  // sample's for seconds.
  const bool starting = initialising();
  const Eigen::Vector3d a = starting ? acc_S : filtered_accel(acc_S, dt);
  const double norm = a.norm();
  if (!(norm > 0.0)) return;
  const bool accelerating = params_.accel_gate > 0.0 && std::abs(norm - params_.gravity) > params_.accel_gate;
  const bool turning =
      params_.accel_gate_rate > 0.0 && dot3(w, w) > params_.accel_gate_rate * params_.accel_gate_rate;
  if (accelerating || turning) {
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
  const Eigen::Vector3d residual = (1.0 / norm) * a - h_vector(q, up_E_);
  const BiasUpdate bias = starting ? BiasUpdate::kHeld : BiasUpdate::kEstimated;
  const Vec7 dx = update_from_attitude<3>(state_.P, h_vector_jacobian(q, up_E_), r1, residual, bias);
  q = apply_decoupled_correction(q, dx.head<4>(), params_.decoupling, CorrectionPart::kTilt);
  if (!starting) {
    const Eigen::Vector3d up_S = h_vector(q, up_E_);
    state_.gyr_bias_S += dx.tail<3>() - up_S * dot3(up_S, dx.tail<3>());
  }
  diag_.accel_used = true;
  diag_.r1_trace = 3.0 * r1;
  diag_.accel_innovation = residual.norm();
}

bool RobustTwoStageEkf::accept_mag(const Eigen::Vector3d& b_E, double norm, double dt) {
  if (!params_.mag_rejection) return true;
  const double dip = -std::asin(std::clamp(dot3(b_E, up_E_), -1.0, 1.0));
  auto& ref = state_.mag_reference;
  if (!ref) ref = MagFieldReference{norm, dip};
  diag_.mag_norm_ratio = norm / ref->norm;
  diag_.mag_dip_error = dip - ref->dip;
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

void RobustTwoStageEkf::set_heading_from(const Eigen::Vector3d& b_E) {
  const double heading_error = std::atan2(north_E_.cross(b_E).dot(up_E_), north_E_.dot(b_E));
  state_.q_StoE = quat_mul<double>(quat_from_rotation_vector(-heading_error * up_E_), state_.q_StoE);
  // What the filter knew of the heading before was nothing, and any correlation it had built with the
  // bias is with that nothing: start the attitude's covariance afresh.
  state_.P.topLeftCorner<4, 4>() = params_.initial_covariance * Eigen::Matrix4d::Identity();
  state_.P.topRightCorner<4, 3>().setZero();
  state_.P.bottomLeftCorner<3, 4>().setZero();
  state_.heading_initialised = true;
  diag_.heading_innovation = -heading_error;
}

void RobustTwoStageEkf::correct_mag(const Eigen::Vector3d& m_S, const Eigen::Vector3d& b_E) {
  const double horizontal_squared = horizontal_fraction_squared(b_E, up_E_);
  if (horizontal_squared < kMinHorizontalFractionSquared) return;
  diag_.mag_used = true;
  if (!state_.heading_initialised) {
    // The first field sample sets the heading, whenever it comes: a linearised update from an arbitrary
    // heading would take many seconds and, through the covariance, turn the error into a bias.
    set_heading_from(b_E);
    return;
  }
  Quat& q = state_.q_StoE;
  const double r2 = params_.mag_noise * params_.mag_noise;
  const BiasUpdate bias = initialising() ? BiasUpdate::kHeld : BiasUpdate::kEstimated;
  Vec7 dx;
  if (!params_.scalar_heading) {
    const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
    const Eigen::Vector3d residual = m_S - h_vector(q, m_E);
    dx = update_from_attitude<3>(state_.P, h_vector_jacobian(q, m_E), r2, residual, bias);
    diag_.r2_trace = 3.0 * r2;
    diag_.heading_innovation = residual.norm();
  } else {
    // A scalar heading observation leaves the tilt covariance alone (see scalar_heading).
    const double heading_error = std::atan2(dot3(north_E_.cross(b_E), up_E_), dot3(north_E_, b_E));
    // ∂(heading)/∂q: the unit rotation about the earth's up moves q along u = ½ [0, up] ⊗ q, |u|² = ¼.
    const Eigen::Vector4d u = 0.5 * quat_mul<double>(Eigen::Vector4d(0.0, up_E_(0), up_E_(1), up_E_(2)), q);
    // σ_m per component of the unit field becomes σ_m / |horizontal part| in heading.
    const double r_heading = r2 / horizontal_squared;
    dx = update_from_attitude<1>(state_.P, Eigen::Matrix<double, 1, 4>(4.0 * u.transpose()), r_heading,
                                 Eigen::Matrix<double, 1, 1>(-heading_error), bias);
    diag_.r2_trace = r_heading;
    diag_.heading_innovation = -heading_error;
  }
  q = apply_decoupled_correction(q, dx.head<4>(), params_.decoupling, CorrectionPart::kHeading);
  if (bias == BiasUpdate::kEstimated) {
    const Eigen::Vector3d up_S = h_vector(q, up_E_);
    state_.gyr_bias_S += up_S * dot3(up_S, dx.tail<3>());
  }
}

void RobustTwoStageEkf::fill_diagnostics() {
  diag_.initialising = initialising();
  diag_.heading_initialised = state_.heading_initialised;
  diag_.bias_estimated = params_.gyro_bias_noise > 0.0 || params_.initial_bias_sigma > 0.0;
  diag_.gyr_bias_S = state_.gyr_bias_S;
  diag_.gyr_bias_sigma = state_.P.bottomRightCorner<3, 3>().diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace mocap::filters
