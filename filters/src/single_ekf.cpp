// SPDX-License-Identifier: MIT
#include "mocap/filters/single_ekf.hpp"

#include "mocap/filters/ekf_models.hpp"
#include "mocap/filters/kalman_update.hpp"
#include "mocap/filters/sample_step.hpp"
#include "mocap/filters/vector_observations.hpp"

namespace mocap::filters {

namespace {
constexpr auto kFields = ekf_noise_fields<SingleEkfParams>();
}  // namespace

std::span<const ParamField<SingleEkfParams>> SingleEkfParams::fields() { return kFields; }

std::vector<ParamError> SingleEkfParams::validate() const {
  std::vector<ParamError> errors;
  require_non_negative(*this, fields(), errors);
  validate_into(errors);
  return errors;
}

SingleEkf::SingleEkf(const SingleEkfParams& params) : params_(params), up_E_(up_axis(params.earth_frame)) {}

void SingleEkf::update(const ImuSample& sample) {
  const SampleStep step = SampleStep::decide(state_.initialised, state_.last_stamp_ns, sample);
  if (step.kind == SampleStep::Kind::kSkip) return;
  state_.last_stamp_ns = sample.stamp_ns;
  if (step.kind == SampleStep::Kind::kInitialise) {
    state_.q_StoE = orientation_from_vectors(sample.acc_S, sample.mag_S, params_.earth_frame);
    state_.P = Eigen::Matrix4d::Identity() * params_.initial_covariance;
    state_.initialised = true;
    return;
  }
  predict(sample.gyr_S, step.dt);
  if (has_accel(sample)) correct(sample.acc_S, sample.mag_S);
}

void SingleEkf::predict(const Eigen::Vector3d& gyr_S, double dt) {
  predict_quaternion(state_.q_StoE, state_.P, gyr_S, dt, params_.gyro_noise);
}

void SingleEkf::correct(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S) {
  Quat& q = state_.q_StoE;
  const double acc_norm = acc_S.norm();
  const double r1 = params_.accel_variance(acc_norm);  // eq. 16
  const Eigen::Vector3d acc_residual = acc_S / acc_norm - h_vector(q, up_E_);
  if (!(mag_S.allFinite() && mag_S.squaredNorm() > 0.0)) {
    q = (q + kalman_update<4, 3>(state_.P, h_vector_jacobian(q, up_E_), Eigen::Vector3d::Constant(r1),
                                 acc_residual))
            .normalized();
    return;
  }
  const Eigen::Vector3d m_S = mag_S.normalized();
  const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
  Eigen::Matrix<double, 6, 4> h;
  h << h_vector_jacobian(q, up_E_), h_vector_jacobian(q, m_E);
  Eigen::Matrix<double, 6, 1> residual;
  residual << acc_residual, m_S - h_vector(q, m_E);
  Eigen::Matrix<double, 6, 1> r;
  r << Eigen::Vector3d::Constant(r1), Eigen::Vector3d::Constant(params_.mag_noise * params_.mag_noise);
  q = (q + kalman_update<4, 6>(state_.P, h, r, residual)).normalized();
}

}  // namespace mocap::filters
