// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace mocap::filters {

/// Memory of a second-order low-pass over 3-vectors (direct form II transposed).
struct LowPassState {
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d s2 = Eigen::Vector3d::Zero();
};

/// Second-order Butterworth low-pass with time constant tau (cutoff √2/(2π·tau), as VQF chooses it), by
/// the bilinear transform for sample time dt. Its second order is what lets it reject the seconds-long
/// back-and-forth accelerations of human motion far better than the first-order EKF gain alone.
class SecondOrderLowPass {
 public:
  SecondOrderLowPass(double tau, double dt) {
    const double k = std::tan(dt / (std::sqrt(2.0) * tau));  // tan(π·f_c·dt)
    const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
    b0_ = k * k * norm;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  }

  /// Memory that outputs x at once and keeps outputting it for a constant input x.
  [[nodiscard]] LowPassState steady(const Eigen::Vector3d& x) const {
    return {(1.0 - b0_) * x, (b0_ - a2_) * x};
  }

  Eigen::Vector3d step(const Eigen::Vector3d& x, LowPassState& m) const {
    const Eigen::Vector3d y = b0_ * x + m.s1;
    m.s1 = 2.0 * b0_ * x - a1_ * y + m.s2;
    m.s2 = b0_ * x - a2_ * y;
    return y;
  }

 private:
  double b0_ = 0.0;  // b1 = 2·b0, b2 = b0 for a Butterworth low-pass
  double a1_ = 0.0;
  double a2_ = 0.0;
};

/// Memory of a low-pass that starts from the mean of its first tau seconds of input rather than from its
/// first sample (VQF's initialisation), so that one noisy first sample does not linger for seconds.
struct MeanStartLowPassState {
  LowPassState memory;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  bool running = false;  ///< the mean is taken; the low-pass runs from it
};

/// One step of `lp` (time constant `tau`) with a mean start: the running mean of the input until tau
/// seconds have been averaged, then the low-pass continuing from that mean.
inline Eigen::Vector3d step_from_mean(const SecondOrderLowPass& lp, double tau, MeanStartLowPassState& m,
                                      const Eigen::Vector3d& x, double dt) {
  if (m.running) return lp.step(x, m.memory);
  m.sum += x;
  m.count += 1.0;
  const Eigen::Vector3d mean = m.sum / m.count;
  if (m.count * dt >= tau) {
    m.memory = lp.steady(mean);
    m.running = true;
  }
  return mean;
}

/// A SecondOrderLowPass for the sample time it runs at, designed at the first sample and again only when
/// dt leaves ±10 % of the design's: a jittery stamp must not redesign it on nearly every sample, and a
/// 10 % error in dt changes the time constant by about as much, far below what matters to its users.
class LowPassAtRate {
 public:
  explicit LowPassAtRate(double tau) : tau_(tau) {}

  [[nodiscard]] const SecondOrderLowPass& at(double dt) {
    if (!design_ || std::abs(dt - design_dt_) > 0.1 * design_dt_) {
      design_.emplace(tau_, dt);
      design_dt_ = dt;
    }
    return *design_;
  }

 private:
  double tau_;
  std::optional<SecondOrderLowPass> design_;
  double design_dt_ = 0.0;
};

}  // namespace mocap::filters
