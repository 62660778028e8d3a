// SPDX-License-Identifier: MIT
#include "evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>

#include "mocap/filters/quaternion.hpp"

namespace mocap::clients::eval {

std::optional<Setting> parse_setting(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) return std::nullopt;
  return Setting{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

std::vector<std::string> apply_settings(filters::FilterParams& params, const std::vector<Setting>& settings) {
  std::vector<std::string> errors;
  for (const Setting& s : settings) {
    if (auto error = filters::set_param(params, s.name, s.value)) errors.push_back(*error);
  }
  // Validating a half-applied set would report follow-on errors of the bad ones.
  if (!errors.empty()) return errors;
  for (const auto& e : filters::validate(params)) errors.push_back(e.field + ": " + e.message);
  return errors;
}

std::vector<filters::Quat> run_filter(const filters::FilterParams& params, const Trial& trial) {
  const auto filter = filters::make_filter(params);
  const bool ned =
      std::visit([](const auto& p) { return p.earth_frame == filters::EarthFrame::kNed; }, params);
  std::vector<filters::Quat> out;
  out.reserve(trial.rows.size());
  for (const TrialRow& row : trial.rows) {
    filter->update(row.sample);
    const filters::Quat q = filter->orientation();
    // q_EnuToNed is a half turn, its own inverse: it also takes NED coordinates to ENU.
    out.push_back(ned ? filters::quat_mul<double>(filters::q_EnuToNed(), q) : q);
  }
  return out;
}

void parallel_for(std::size_t count, const std::function<void(std::size_t)>& job) {
  std::vector<std::exception_ptr> errors(count);
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        job(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const auto n_threads = std::min<std::size_t>(kThreads, count);
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace mocap::clients::eval
