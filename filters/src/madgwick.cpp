// SPDX-License-Identifier: MIT
#include "mocap/filters/madgwick.hpp"

#include <array>

#include "mocap/filters/ekf_models.hpp"
#include "mocap/filters/sample_step.hpp"
#include "mocap/filters/vector_observations.hpp"

namespace mocap::filters {

namespace {
using P = MadgwickParams;
constexpr std::array<ParamField<P>, 2> kFields{{
    {"beta", "gradient step (rad/s)", &P::beta},
    {"earth_frame", "enu or ned", &P::earth_frame},
}};
}  // namespace

std::span<const ParamField<P>> MadgwickParams::fields() { return kFields; }

std::vector<ParamError> MadgwickParams::validate() const {
  std::vector<ParamError> errors;
  require_non_negative(*this, fields(), errors);
  return errors;
}

Madgwick::Madgwick(const MadgwickParams& params) : params_(params), up_E_(up_axis(params.earth_frame)) {}

void Madgwick::update(const ImuSample& sample) {
  const SampleStep step = SampleStep::decide(state_.initialised, state_.last_stamp_ns, sample);
  if (step.kind == SampleStep::Kind::kSkip) return;
  state_.last_stamp_ns = sample.stamp_ns;
  Quat& q = state_.q_StoE;
  if (step.kind == SampleStep::Kind::kInitialise) {
    q = orientation_from_vectors(sample.acc_S, sample.mag_S, params_.earth_frame);
    state_.initialised = true;
    return;
  }
  Eigen::Vector4d q_dot = 0.5 * omega_matrix(sample.gyr_S) * q;
  if (has_accel(sample)) {
    // ∇f = Jᵀ f with f = h(q) − measurement (Madgwick's eqs. 25–34 in matrix form).
    Eigen::Vector4d gradient =
        h_vector_jacobian(q, up_E_).transpose() * (h_vector(q, up_E_) - sample.acc_S.normalized());
    if (sample.has_mag()) {
      const Eigen::Vector3d m_S = sample.mag_S.normalized();
      const Eigen::Vector3d m_E = mag_reference(q, m_S, params_.earth_frame);
      gradient += h_vector_jacobian(q, m_E).transpose() * (h_vector(q, m_E) - m_S);
    }
    const double norm = gradient.norm();
    if (norm > 0.0) q_dot -= params_.beta * gradient / norm;
  }
  q = (q + step.dt * q_dot).normalized();
}

}  // namespace mocap::filters
