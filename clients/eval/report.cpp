// SPDX-License-Identifier: MIT
#include "report.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace mocap::clients::eval {

namespace {

std::string format_deg(double v) {
  if (std::isnan(v)) return "n/a";
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.3f", v);
  return buf.data();
}

std::string pad_left(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string pad_right(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

constexpr std::size_t kNumberWidth = 12;

std::string metric_columns(const BroadRmse& r) {
  return pad_left(format_deg(r.total_deg), kNumberWidth) + pad_left(format_deg(r.heading_deg), kNumberWidth) +
         pad_left(format_deg(r.inclination_deg), kNumberWidth);
}

std::string metric_header() {
  return pad_left("total", kNumberWidth) + pad_left("heading", kNumberWidth) +
         pad_left("inclination", kNumberWidth);
}

nlohmann::ordered_json param_value_json(const std::string& text) {
  if (text == "true" || text == "false") return text == "true";
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec == std::errc() && ptr == text.data() + text.size()) return v;
  return text;
}

nlohmann::ordered_json degrees_json(double v) {
  return std::isnan(v) ? nlohmann::ordered_json() : nlohmann::ordered_json(v);
}

}  // namespace

std::string params_line(const filters::FilterParams& params) {
  std::string out = "filter " + std::string(filters::filter_name(params)) + ":";
  for (const auto& [name, value] : filters::list_params(params)) out += " " + name + "=" + value;
  return out;
}

void print_metrics_table(std::ostream& out, const std::vector<std::string>& names,
                         const std::vector<BroadRmse>& results, const BroadRmse& mean) {
  const std::string mean_label =
      "mean of " +
      std::to_string(std::count_if(results.begin(), results.end(), [](const auto& r) { return r.valid(); })) +
      " trials";
  std::size_t width = mean_label.size();
  for (const auto& n : names) width = std::max(width, n.size());
  out << pad_right("trial", width) << pad_left("samples", kNumberWidth) << metric_header()
      << "   (RMSE, deg)\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    out << pad_right(names[i], width) << pad_left(std::to_string(results[i].samples), kNumberWidth)
        << metric_columns(results[i]) << '\n';
  }
  out << pad_right(mean_label, width) << pad_left(std::to_string(mean.samples), kNumberWidth)
      << metric_columns(mean) << '\n';
}

void print_sweep(std::ostream& out, const filters::FilterParams& base,
                 const std::vector<SweepResult>& results) {
  out << pad_left("rank", 6) << metric_header() << "   combination (mean RMSE over the trials, deg)\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    out << pad_left(std::to_string(i + 1), 6) << metric_columns(results[i].mean) << "  ";
    for (const Setting& s : results[i].settings) out << ' ' << s.name << '=' << s.value;
    out << '\n';
  }
  if (results.empty()) return;
  out << "best: --filter " << filters::filter_name(base);
  // The base --set values are part of the winning set: list them too, minus the swept ones.
  const auto& best = results.front().settings;
  const auto defaults = filters::list_params(*filters::default_params(filters::filter_name(base)));
  const auto effective = filters::list_params(base);
  for (std::size_t i = 0; i < effective.size(); ++i) {
    const bool swept =
        std::any_of(best.begin(), best.end(), [&](const Setting& s) { return s.name == effective[i].first; });
    if (!swept && effective[i].second != defaults[i].second) {
      out << " --set " << effective[i].first << '=' << effective[i].second;
    }
  }
  for (const Setting& s : best) out << " --set " << s.name << '=' << s.value;
  out << '\n';
}

nlohmann::ordered_json metrics_json(const BroadRmse& r) {
  return {{"total_rmse_deg", degrees_json(r.total_deg)},
          {"heading_rmse_deg", degrees_json(r.heading_deg)},
          {"inclination_rmse_deg", degrees_json(r.inclination_deg)},
          {"samples", r.samples}};
}

nlohmann::ordered_json filter_json(const filters::FilterParams& params) {
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  for (const auto& [name, value] : filters::list_params(params)) p[name] = param_value_json(value);
  return {{"filter", filters::filter_name(params)}, {"params", p}};
}

nlohmann::ordered_json trials_json(const std::vector<std::string>& names,
                                   const std::vector<BroadRmse>& results) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < names.size(); ++i) out[names[i]] = metrics_json(results[i]);
  return out;
}

void write_json(const std::filesystem::path& path, const nlohmann::ordered_json& doc) {
  std::ofstream out(path);
  out << doc.dump(2) << '\n';
  if (!out) throw std::runtime_error(path.string() + ": cannot write the JSON file");
}

}  // namespace mocap::clients::eval
