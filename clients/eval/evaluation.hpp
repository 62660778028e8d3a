// SPDX-License-Identifier: MIT
// The pieces of mocap-eval that do not talk to the user: filter settings, running a filter over a trial,
// and spreading independent jobs over a few threads.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/clients/trial_csv.hpp"
#include "mocap/filters/orientation_filter.hpp"

namespace mocap::clients::eval {

/// One `name=value` filter setting.
struct Setting {
  std::string name;
  std::string value;
};

/// Splits "name=value" at the first '='; nullopt without a '=' or with an empty name or value.
std::optional<Setting> parse_setting(std::string_view text);

/// Applies the settings in order, then validates: every problem as one message naming the parameter.
std::vector<std::string> apply_settings(filters::FilterParams& params, const std::vector<Setting>& settings);

/// A fresh filter fed every row in order; element i is its sensor→ENU orientation after row i (identity
/// before initialisation). NED filters are rotated into ENU, the frame of the truth and of the CSVs.
std::vector<filters::Quat> run_filter(const filters::FilterParams& params, const Trial& trial);

/// The threads mocap-eval uses: the machines it runs on have two cores.
inline constexpr unsigned kThreads = 2;

/// Calls job(i) for every i in [0, count) on up to kThreads threads. If jobs throw, rethrows the
/// exception of the lowest index, so that the error reported does not depend on scheduling.
void parallel_for(std::size_t count, const std::function<void(std::size_t)>& job);

}  // namespace mocap::clients::eval
