// SPDX-License-Identifier: MIT
// mocap-eval: runs an orientation filter over BROAD-layout CSV trials offline and prints the BROAD error
// metrics, or sweeps filter parameters for the one set that is best over all trials together.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evaluation.hpp"
#include "mocap/clients/broad_metrics.hpp"
#include "mocap/clients/trial_csv.hpp"
#include "mocap/program/command_line.hpp"
#include "mocap/program/exit_codes.hpp"
#include "report.hpp"
#include "sweep.hpp"

namespace fs = std::filesystem;
namespace eval = mocap::clients::eval;
namespace filters = mocap::filters;
using mocap::clients::BroadRmse;
using mocap::clients::Trial;

namespace {

namespace program = mocap::program;
constexpr std::string_view kDefaultFilter = filters::kFilterNames[0];

struct Options {
  std::string filter{kDefaultFilter};
  std::vector<std::string> sets;
  std::vector<std::string> sweeps;
  std::string out_dir;
  std::string json_file;
  std::vector<std::string> trials;
};

/// --help describes the parameters of the filter named on the command line, which CLI11 only knows after
/// parsing, so the name is looked up before.
std::string filter_from_argv(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--filter" && i + 1 < argc) return argv[i + 1];
    if (arg.starts_with("--filter=")) return std::string(arg.substr(9));
  }
  return std::string(kDefaultFilter);
}

std::string parameter_help(const std::string& filter) {
  std::string out =
      "\nFilters: " + filters::filter_names_list() + " (default " + std::string(kDefaultFilter) + ").\n";
  const auto params = filters::default_params(filter);
  if (!params) return out;
  out += "\nParameters of " + filter +
         " for --set/--sweep (default in brackets; `--filter NAME --help` shows "
         "another filter's):\n";
  const auto values = filters::list_params(*params);
  const auto helps = filters::describe_params(*params);
  std::size_t width = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    width = std::max(width, values[i].first.size() + values[i].second.size() + 3);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::string left = values[i].first + " [" + values[i].second + "]";
    left.resize(width, ' ');
    out += "  " + left + "  " + helps[i].second + "\n";
  }
  out +=
      "\nExamples:\n"
      "  mocap-eval --filter madgwick --set beta=0.12 --json m.json ../shared/data/broad/*.csv\n"
      "  mocap-eval --sweep gyro_noise=0.005,0.01,0.02 --sweep k_a=0.5,1,2 ../shared/data/broad/*.csv\n";
  return out;
}

void print_errors(const std::vector<std::string>& errors) {
  for (const auto& e : errors) std::cerr << "mocap-eval: " << e << '\n';
}

/// The parameters from --filter and --set, or the problems with them.
std::optional<filters::FilterParams> build_params(const Options& opt) {
  auto params = filters::default_params(opt.filter);
  std::vector<eval::Setting> settings;
  std::vector<std::string> errors;
  for (const auto& text : opt.sets) {
    if (auto s = eval::parse_setting(text)) {
      settings.push_back(*s);
    } else {
      errors.push_back("--set '" + text + "': expected NAME=VALUE");
    }
  }
  if (errors.empty()) errors = eval::apply_settings(*params, settings);
  if (!errors.empty()) {
    print_errors(errors);
    std::cerr << "mocap-eval: see --filter " << opt.filter << " --help for the parameters\n";
    return std::nullopt;
  }
  return params;
}

/// Problems known before reading anything: two trials with one name would share an output file and a
/// JSON key, and --out must never overwrite an input.
std::vector<std::string> check_paths(const Options& opt) {
  std::vector<std::string> errors;
  for (std::size_t i = 0; i < opt.trials.size(); ++i) {
    const fs::path path(opt.trials[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (fs::path(opt.trials[j]).filename() == path.filename()) {
        errors.push_back("two trials are named " + path.filename().string() + ": " + opt.trials[j] + " and " +
                         opt.trials[i]);
      }
    }
    if (!opt.out_dir.empty()) {
      std::error_code ec;
      if (fs::equivalent(fs::path(opt.out_dir) / path.filename(), path, ec)) {
        errors.push_back("--out " + opt.out_dir + " would overwrite the input " + opt.trials[i]);
      }
    }
  }
  return errors;
}

std::vector<Trial> read_trials(const std::vector<std::string>& paths) {
  std::vector<Trial> trials(paths.size());
  eval::parallel_for(paths.size(),
                     [&](std::size_t i) { trials[i] = mocap::clients::read_trial_csv(paths[i]); });
  return trials;
}

std::vector<std::string> trial_names(const std::vector<Trial>& trials) {
  std::vector<std::string> names;
  for (const auto& t : trials) names.push_back(t.name);
  return names;
}

void evaluate(const Options& opt, const filters::FilterParams& params, const std::vector<Trial>& trials) {
  if (!opt.out_dir.empty()) fs::create_directories(opt.out_dir);
  std::vector<BroadRmse> results(trials.size());
  eval::parallel_for(trials.size(), [&](std::size_t i) {
    const auto estimates = eval::run_filter(params, trials[i]);
    results[i] = mocap::clients::broad_rmse(trials[i], estimates);
    if (opt.out_dir.empty()) return;
    std::vector<mocap::clients::OrientationRow> rows(estimates.size());
    for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = {trials[i].rows[r].t, estimates[r]};
    mocap::clients::write_orientation_csv(fs::path(opt.out_dir) / fs::path(opt.trials[i]).filename(), rows);
  });
  const BroadRmse mean = mocap::clients::mean_rmse(results);
  const auto names = trial_names(trials);
  std::cout << eval::params_line(params) << '\n';
  eval::print_metrics_table(std::cout, names, results, mean);
  if (!opt.json_file.empty()) {
    auto doc = eval::filter_json(params);
    doc["trials"] = eval::trials_json(names, results);
    doc["mean"] = eval::metrics_json(mean);
    eval::write_json(opt.json_file, doc);
  }
}

/// The sweep's combinations from --sweep on top of `base`, or the problems with them.
std::optional<std::vector<eval::Candidate>> build_candidates(const Options& opt,
                                                             const filters::FilterParams& base) {
  std::vector<eval::SweepAxis> axes;
  std::vector<std::string> errors;
  for (const auto& text : opt.sweeps) {
    if (auto axis = eval::parse_sweep_axis(text)) {
      axes.push_back(*axis);
    } else {
      errors.push_back("--sweep '" + text + "': expected NAME=V1,V2,...");
    }
  }
  auto candidates =
      errors.empty() ? eval::make_candidates(base, axes, errors) : std::vector<eval::Candidate>{};
  if (!errors.empty()) {
    print_errors(errors);
    return std::nullopt;
  }
  return candidates;
}

int sweep(const Options& opt, const filters::FilterParams& base,
          const std::vector<eval::Candidate>& candidates, const std::vector<Trial>& trials) {
  std::vector<std::string> errors;
  for (const auto& t : trials) {
    if (!t.has_truth) errors.push_back("--sweep needs ground truth, and " + t.name + " has none");
  }
  if (!errors.empty()) {
    print_errors(errors);
    return program::kExitConfig;
  }
  std::cout << "base " << eval::params_line(base) << '\n'
            << "sweeping " << candidates.size() << " combinations over " << trials.size() << " trials\n";
  const auto results = eval::run_sweep(candidates, trials);
  eval::print_sweep(std::cout, base, results);
  if (!opt.json_file.empty()) {
    const auto names = trial_names(trials);
    auto doc = eval::filter_json(base);
    doc["trials"] = names;
    auto& combos = doc["combinations"] = nlohmann::ordered_json::array();
    for (const auto& r : results) {
      nlohmann::ordered_json set = nlohmann::ordered_json::object();
      for (const auto& s : r.settings) set[s.name] = s.value;
      combos.push_back({{"set", set},
                        {"mean", eval::metrics_json(r.mean)},
                        {"trials", eval::trials_json(names, r.trials)}});
    }
    eval::write_json(opt.json_file, doc);
  }
  return program::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "Runs an orientation filter over IMU trials in the BROAD CSV layout and prints the BROAD error "
      "metrics\n"
      "(RMSE of the total, heading and inclination error over the movement phase, in degrees; see\n"
      "../shared/data/broad/README.md), or sweeps parameters for the one set best over all trials.",
      "mocap-eval"};
  program::add_conventions(app, "mocap-eval", parameter_help(filter_from_argv(argc, argv)));
  std::vector<std::string> names(std::begin(filters::kFilterNames), std::end(filters::kFilterNames));
  app.add_option("--filter", opt.filter, "filter to run")->check(CLI::IsMember(names))->capture_default_str();
  app.add_option("--set", opt.sets, "NAME=VALUE: override one filter parameter (repeatable)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* out =
      app.add_option("--out", opt.out_dir,
                     "write each trial's estimate to DIR/<trial file name> as t,qw,qx,qy,qz (sensor->ENU)");
  app.add_option("--json", opt.json_file, "also write the metrics (or the sweep) as JSON to FILE");
  app.add_option(
         "--sweep", opt.sweeps,
         "NAME=V1,V2,...: try every combination of the listed values (repeatable) and rank them by the "
         "mean total RMSE over all trials")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->excludes(out);
  app.add_option("trials", opt.trials, "trial CSV files (t,gyr_*,acc_*,mag_*[,opt_q*,movement])")->required();
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;

  const auto params = build_params(opt);
  if (!params) return program::kExitUsage;
  if (const auto errors = check_paths(opt); !errors.empty()) {
    print_errors(errors);
    return program::kExitUsage;
  }
  std::optional<std::vector<eval::Candidate>> candidates;
  if (!opt.sweeps.empty()) {
    candidates = build_candidates(opt, *params);
    if (!candidates) return program::kExitUsage;
  }
  std::vector<Trial> trials;
  try {
    trials = read_trials(opt.trials);
  } catch (const std::exception& e) {
    // CsvError's text already is "FILE:LINE: message".
    std::cerr << "mocap-eval: " << e.what() << '\n';
    return program::kExitConfig;
  }
  try {
    if (candidates) return sweep(opt, *params, *candidates, trials);
    evaluate(opt, *params, trials);
    return program::kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "mocap-eval: " << e.what() << '\n';
    return program::kExitRuntime;
  }
}
