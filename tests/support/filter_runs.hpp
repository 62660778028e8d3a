// SPDX-License-Identifier: MIT
// Running any of the concrete filters (TwoStageEkf, SingleEkf, Madgwick: each has update() and
// state().q_StoE) over a trace, and scoring the result against the trace's truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mocap/clients/simulated_motion.hpp"
#include "quat_matchers.hpp"

namespace mocap::test {

/// Feeds every sample and returns the orientation after each.
template <class Filter>
std::vector<Quat> run_filter(Filter& filter, const std::vector<ImuSample>& samples) {
  std::vector<Quat> out;
  out.reserve(samples.size());
  for (const ImuSample& s : samples) {
    filter.update(s);
    out.push_back(filter.state().q_StoE);
  }
  return out;
}

/// Error statistics of estimates against truth over the samples [first, last).
struct ErrorStats {
  double rms = 0.0;
  double max = 0.0;
};

/// error(estimate, truth) → rad, e.g. rotation_angle or the inclination of the correction between them.
template <class Error>
ErrorStats error_stats(const std::vector<Quat>& estimates, const std::vector<Quat>& truth, std::size_t first,
                       std::size_t last, const Error& error) {
  ErrorStats stats;
  double sum_sq = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double e = error(estimates[i], truth[i]);
    sum_sq += e * e;
    stats.max = std::max(stats.max, e);
  }
  stats.rms = std::sqrt(sum_sq / static_cast<double>(last - first));
  return stats;
}

/// Initialises the filter from `first` (its first usable sample), then moves its orientation to `start`,
/// keeping the rest of the state: an offset start for convergence tests.
template <class Filter>
void initialise_at(Filter& filter, const ImuSample& first, const Quat& start) {
  filter.update(first);
  auto state = filter.state();
  state.q_StoE = start;
  filter.set_state(state);
}

/// Names the ENU/NED instances of parameterised tests.
inline std::string frame_name(const ::testing::TestParamInfo<EarthFrame>& info) {
  return info.param == EarthFrame::kEnu ? "Enu" : "Ned";
}

inline double inclination_error(const Quat& estimate, const Quat& truth) {
  return inclination_angle(correction_rotation(estimate, truth));
}

inline double heading_error(const Quat& estimate, const Quat& truth) {
  return heading_angle(correction_rotation(estimate, truth));
}

}  // namespace mocap::test
