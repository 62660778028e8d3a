// SPDX-License-Identifier: MIT
#include "mocap/clients/broad_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "mocap/filters/quaternion.hpp"

namespace mocap::clients {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double rms_deg(double sum_sq_rad, std::size_t n) {
  return std::sqrt(sum_sq_rad / static_cast<double>(n)) * kDegPerRad;
}

}  // namespace

OrientationError orientation_error(const filters::Quat& q_imu, const filters::Quat& q_opt) {
  const filters::Quat q_e =
      filters::quat_mul<double>(q_imu.normalized(), filters::quat_conj<double>(q_opt.normalized()))
          .normalized();
  const double w = std::abs(q_e(0));
  const double z = std::abs(q_e(3));
  OrientationError e;
  e.total = 2.0 * std::acos(std::clamp(w, 0.0, 1.0));
  // atan2 instead of BROAD's atan(|z/w|): the same value, and still defined when w is 0 (a 180° error).
  e.heading = 2.0 * std::atan2(z, w);
  e.inclination = 2.0 * std::acos(std::clamp(std::sqrt(w * w + z * z), 0.0, 1.0));
  return e;
}

BroadRmse broad_rmse(const Trial& trial, std::span<const filters::Quat> estimates) {
  if (estimates.size() != trial.rows.size()) {
    throw std::invalid_argument("broad_rmse: " + std::to_string(estimates.size()) + " estimates for " +
                                std::to_string(trial.rows.size()) + " rows of " + trial.name);
  }
  double sum_total = 0.0;
  double sum_heading = 0.0;
  double sum_inclination = 0.0;
  BroadRmse out;
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    const TrialRow& row = trial.rows[i];
    if (!row.movement || !row.truth_StoE.allFinite()) continue;
    const OrientationError e = orientation_error(estimates[i], row.truth_StoE);
    sum_total += e.total * e.total;
    sum_heading += e.heading * e.heading;
    sum_inclination += e.inclination * e.inclination;
    ++out.samples;
  }
  if (out.samples == 0) return out;
  out.total_deg = rms_deg(sum_total, out.samples);
  out.heading_deg = rms_deg(sum_heading, out.samples);
  out.inclination_deg = rms_deg(sum_inclination, out.samples);
  return out;
}

BroadRmse mean_rmse(std::span<const BroadRmse> trials) {
  BroadRmse sum{0.0, 0.0, 0.0, 0};
  std::size_t valid = 0;
  for (const BroadRmse& r : trials) {
    if (!r.valid()) continue;
    sum.total_deg += r.total_deg;
    sum.heading_deg += r.heading_deg;
    sum.inclination_deg += r.inclination_deg;
    sum.samples += r.samples;
    ++valid;
  }
  if (valid == 0) return {};
  const auto n = static_cast<double>(valid);
  return {sum.total_deg / n, sum.heading_deg / n, sum.inclination_deg / n, sum.samples};
}

}  // namespace mocap::clients
