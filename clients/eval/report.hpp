// SPDX-License-Identifier: MIT
// What mocap-eval shows: metric tables for people, JSON for scripts.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "mocap/clients/broad_metrics.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "sweep.hpp"

namespace mocap::clients::eval {

/// "filter two_stage_ekf: gyro_noise=0.01 accel_noise=0.05 ...": the effective configuration in one line.
std::string params_line(const filters::FilterParams& params);

/// Per-trial RMSEs (n/a without truth) and the mean row; `names[i]` labels `results[i]`.
void print_metrics_table(std::ostream& out, const std::vector<std::string>& names,
                         const std::vector<BroadRmse>& results, const BroadRmse& mean);

/// Every combination best first, then the best one as a `--set` list ready to paste.
void print_sweep(std::ostream& out, const filters::FilterParams& base,
                 const std::vector<SweepResult>& results);

/// {"total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg", "samples"}, nulls when invalid.
nlohmann::ordered_json metrics_json(const BroadRmse& r);
/// {"filter": name, "params": {name: value}}: numbers and booleans as JSON numbers and booleans.
nlohmann::ordered_json filter_json(const filters::FilterParams& params);
/// {"<name>": metrics_json, ...}
nlohmann::ordered_json trials_json(const std::vector<std::string>& names,
                                   const std::vector<BroadRmse>& results);

/// Writes `doc` indented; throws std::runtime_error naming the file when it cannot.
void write_json(const std::filesystem::path& path, const nlohmann::ordered_json& doc);

}  // namespace mocap::clients::eval
