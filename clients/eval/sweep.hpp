// SPDX-License-Identifier: MIT
// The parameter sweep of mocap-eval: one parameter set for all trials at once, chosen by the mean total
// RMSE over the trials (as BROAD picks its TAGP), never a set per trial.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evaluation.hpp"
#include "mocap/clients/broad_metrics.hpp"

namespace mocap::clients::eval {

/// The values one parameter takes in the sweep.
struct SweepAxis {
  std::string name;
  std::vector<std::string> values;
};

/// Parses "name=v1,v2,..."; nullopt when the name or any value is empty.
std::optional<SweepAxis> parse_sweep_axis(std::string_view text);

/// One point of the sweep: its settings on top of the base parameters, and the parameters that gives.
struct Candidate {
  std::vector<Setting> settings;
  filters::FilterParams params;
};

/// Every combination of the axes (the first varying slowest) applied to `base`. Problems (unknown name,
/// bad value, a combination that fails validation, a parameter swept twice) are appended to `errors`,
/// each once.
std::vector<Candidate> make_candidates(const filters::FilterParams& base, const std::vector<SweepAxis>& axes,
                                       std::vector<std::string>& errors);

struct SweepResult {
  std::vector<Setting> settings;
  std::vector<BroadRmse> trials;  ///< in the order of the trials given
  BroadRmse mean;
};

/// Runs every candidate over every trial on kThreads threads; sorted by mean total RMSE, best first
/// (a diverged candidate with NaN errors last).
std::vector<SweepResult> run_sweep(const std::vector<Candidate>& candidates,
                                   const std::vector<Trial>& trials);

}  // namespace mocap::clients::eval
