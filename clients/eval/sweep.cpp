// SPDX-License-Identifier: MIT
#include "sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mocap::clients::eval {

namespace {

void add_once(std::vector<std::string>& errors, std::string message) {
  if (std::find(errors.begin(), errors.end(), message) == errors.end()) errors.push_back(std::move(message));
}

std::string describe(const std::vector<Setting>& settings) {
  std::string out;
  for (const Setting& s : settings) out += (out.empty() ? "" : " ") + s.name + "=" + s.value;
  return out;
}

}  // namespace

std::optional<SweepAxis> parse_sweep_axis(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) return std::nullopt;
  SweepAxis axis{std::string(text.substr(0, eq)), {}};
  std::string_view rest = text.substr(eq + 1);
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view value = rest.substr(0, comma);
    if (value.empty()) return std::nullopt;
    axis.values.emplace_back(value);
    if (comma == std::string_view::npos) return axis;
    rest.remove_prefix(comma + 1);
  }
}

std::vector<Candidate> make_candidates(const filters::FilterParams& base, const std::vector<SweepAxis>& axes,
                                       std::vector<std::string>& errors) {
  const std::size_t errors_before = errors.size();
  for (std::size_t a = 0; a < axes.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (axes[a].name == axes[b].name) add_once(errors, "--sweep " + axes[a].name + " is given twice");
    }
    // Each value alone first, so that a bad value is reported once and not in every combination.
    for (const std::string& value : axes[a].values) {
      filters::FilterParams probe = base;
      if (auto error = filters::set_param(probe, axes[a].name, value)) add_once(errors, "--sweep " + *error);
    }
  }
  if (errors.size() != errors_before) return {};

  std::vector<Candidate> out;
  std::vector<std::size_t> index(axes.size(), 0);
  while (true) {
    Candidate c{{}, base};
    for (std::size_t a = 0; a < axes.size(); ++a)
      c.settings.push_back({axes[a].name, axes[a].values[index[a]]});
    const auto problems = apply_settings(c.params, c.settings);
    for (const auto& p : problems) add_once(errors, "--sweep combination " + describe(c.settings) + ": " + p);
    if (problems.empty()) out.push_back(std::move(c));
    // Odometer increment, the last axis fastest.
    std::size_t a = axes.size();
    while (a > 0 && ++index[a - 1] == axes[a - 1].values.size()) index[--a] = 0;
    if (a == 0) break;
  }
  return out;
}

std::vector<SweepResult> run_sweep(const std::vector<Candidate>& candidates,
                                   const std::vector<Trial>& trials) {
  std::vector<SweepResult> results(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    results[c].settings = candidates[c].settings;
    results[c].trials.resize(trials.size());
  }
  // One job per (candidate, trial): the trials differ in length, so finer jobs balance the two threads.
  parallel_for(candidates.size() * trials.size(), [&](std::size_t job) {
    const std::size_t c = job / trials.size();
    const std::size_t t = job % trials.size();
    results[c].trials[t] = broad_rmse(trials[t], run_filter(candidates[c].params, trials[t]));
  });
  for (auto& r : results) r.mean = mean_rmse(r.trials);
  const auto key = [](const SweepResult& r) {
    return std::isnan(r.mean.total_deg) ? std::numeric_limits<double>::infinity() : r.mean.total_deg;
  };
  std::stable_sort(results.begin(), results.end(),
                   [&](const SweepResult& a, const SweepResult& b) { return key(a) < key(b); });
  return results;
}

}  // namespace mocap::clients::eval
