// SPDX-License-Identifier: MIT
#include "mocap/filters/single_ekf.hpp"

#include "mocap/filters/ekf_models.hpp"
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
  Quat& q = state_.q_StoE;
  const Eigen::Matrix4d a = transition(gyr_S, dt);
  const Eigen::Matrix<double, 4, 3> g = (0.5 * dt) * xi_matrix(q);
  state_.P = a * state_.P * a.transpose() + (params_.gyro_noise * params_.gyro_noise) * g * g.transpose();
  q = (a * q).normalized();
}

void SingleEkf::correct(const Eigen::Vector3d& acc_S, const Eigen::Vector3d& mag_S) {
  Quat& q = state_.q_StoE;
  const double acc_norm = acc_S.norm();
  const double r1 = params_.accel_variance(acc_norm);
  const bool use_mag = mag_S.allFinite() && mag_S.squaredNorm() > 0.0;
  if (!use_mag) {
    const Eigen::Matrix<double, 3, 4> h = h_vector_jacobian(q, up_E_);
    const Eigen::Matrix3d s = h * state_.P * h.transpose() + r1 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 4, 3> k = state_.P * h.transpose() * s.inverse();
    q = (q + k * (acc_S / acc_norm - h_vector(q, up_E_))).normalized();
    state_.P = (Eigen::Matrix4d::Identity() - k * h) * state_.P;
    return;
  }
  const Eigen::Vector3d m_S = mag_S.normalized();
  const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
  Eigen::Matrix<double, 6, 4> h;
  h << h_vector_jacobian(q, up_E_), h_vector_jacobian(q, m_E);
  Eigen::Matrix<double, 6, 1> residual;
  residual << acc_S / acc_norm - h_vector(q, up_E_), m_S - h_vector(q, m_E);
  Eigen::Matrix<double, 6, 6> s = h * state_.P * h.transpose();
  s.diagonal().head<3>().array() += r1;
  s.diagonal().tail<3>().array() += params_.mag_noise * params_.mag_noise;
  const Eigen::Matrix<double, 4, 6> k = state_.P * h.transpose() * s.inverse();
  q = (q + k * residual).normalized();
  state_.P = (Eigen::Matrix4d::Identity() - k * h) * state_.P;
}

}  // namespace mocap::filters
