// SPDX-License-Identifier: MIT
#include "mocap/filters/two_stage_ekf.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "mocap/filters/decoupled_correction.hpp"
#include "mocap/filters/ekf_models.hpp"
#include "mocap/filters/kalman_update.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/sample_step.hpp"
#include "mocap/filters/vector_observations.hpp"

namespace mocap::filters {

namespace {
using P = TwoStageEkfParams;
constexpr auto kFields = [] {
  std::array<ParamField<P>, 8> fields{};
  const auto noise = ekf_noise_fields<P>();
  std::copy(noise.begin(), noise.end(), fields.begin());
  fields.back() = {"decoupling", "literal (eqs. 21/26) or geometric (earth-frame rotations)", &P::decoupling};
  return fields;
}();
}  // namespace

std::span<const ParamField<P>> TwoStageEkfParams::fields() { return kFields; }

std::vector<ParamError> TwoStageEkfParams::validate() const {
  std::vector<ParamError> errors;
  require_non_negative(*this, fields(), errors);
  validate_into(errors);
  return errors;
}

TwoStageEkf::TwoStageEkf(const TwoStageEkfParams& params)
    : params_(params),
      up_E_(up_axis(params.earth_frame)),
      north_E_(north_axis(params.earth_frame)),
      P0_(Eigen::Matrix4d::Identity() * params.initial_covariance) {}

void TwoStageEkf::initialise(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S) {
  state_.q_StoE = orientation_from_vectors(acc_S, mag_S, params_.earth_frame);
  state_.P = P0_;
  state_.initialised = true;
}

void TwoStageEkf::update(const ImuSample& sample) {
  diag_ = {};
  const SampleStep step = SampleStep::decide(state_.initialised, state_.last_stamp_ns, sample);
  diag_.skipped = step.kind == SampleStep::Kind::kSkip;
  if (diag_.skipped) return;
  state_.last_stamp_ns = sample.stamp_ns;
  if (step.kind == SampleStep::Kind::kInitialise) {
    initialise(sample.acc_S, sample.mag_S);
    return;
  }
  diag_.dt = step.dt;
  predict(sample.gyr_S, step.dt);
  if (has_accel(sample)) correct_accel(sample.acc_S);
  if (sample.has_mag()) correct_mag(sample.mag_S);
}

void TwoStageEkf::predict(const Eigen::Vector3d& gyr_S, double dt) {
  predict_quaternion(state_.q_StoE, state_.P, gyr_S, dt, params_.gyro_noise);  // eqs. 13, 15, 3
}

void TwoStageEkf::correct_accel(const Eigen::Vector3d& acc_S) {
  const double norm = acc_S.norm();
  const double r1 = params_.accel_variance(norm);  // eq. 16
  Quat& q = state_.q_StoE;
  const Eigen::Matrix<double, 3, 4> h1 = h_vector_jacobian(q, up_E_);
  const Eigen::Vector3d residual = acc_S / norm - h_vector(q, up_E_);  // eq. 20
  const Eigen::Vector4d dq = kalman_update<4, 3>(state_.P, h1, Eigen::Vector3d::Constant(r1), residual);
  q = apply_decoupled_correction(q, dq, params_.decoupling, CorrectionPart::kTilt);  // eq. 21
  diag_.accel_used = true;
  diag_.r1_trace = 3.0 * r1;
}

void TwoStageEkf::correct_mag(const Eigen::Vector3d& mag_S) {
  const Eigen::Vector3d m_S = mag_S.normalized();
  Quat& q = state_.q_StoE;
  const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
  const double r2 = params_.mag_noise * params_.mag_noise;
  const Eigen::Matrix<double, 3, 4> h2 = h_vector_jacobian(q, m_E);
  const Eigen::Vector3d residual = m_S - h_vector(q, m_E);  // eq. 25
  // eq. 27 is printed with K₁; it means K₂.
  const Eigen::Vector4d dq = kalman_update<4, 3>(state_.P, h2, Eigen::Vector3d::Constant(r2), residual);
  q = apply_decoupled_correction(q, dq, params_.decoupling, CorrectionPart::kHeading);  // eq. 26
  diag_.mag_used = true;
  diag_.r2_trace = 3.0 * r2;
}

}  // namespace mocap::filters
