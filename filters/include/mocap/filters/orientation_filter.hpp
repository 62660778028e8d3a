// SPDX-License-Identifier: MIT
// Picking a filter by name: one small virtual interface for tools and the server, while each concrete
// filter class stays directly usable (and benchmarkable) without the virtual call.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "mocap/filters/filter_diagnostics.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/filters/madgwick.hpp"
#include "mocap/filters/robust_two_stage_ekf.hpp"
#include "mocap/filters/single_ekf.hpp"
#include "mocap/filters/two_stage_ekf.hpp"

namespace mocap::filters {

/// The Params of one filter; the alternative chosen is the filter's kind.
using FilterParams =
    std::variant<RobustTwoStageEkfParams, TwoStageEkfParams, SingleEkfParams, MadgwickParams>;

/// The names the kinds go by in YAML and on command lines, in FilterParams' order; the first is the
/// default wherever a filter is not named.
inline constexpr std::string_view kFilterNames[] = {"robust_two_stage_ekf", "two_stage_ekf", "single_ekf",
                                                    "madgwick"};

/// Default Params of the filter called `name`, or nullopt for an unknown name.
std::optional<FilterParams> default_params(std::string_view name);
/// The name of the filter these Params belong to.
std::string_view filter_name(const FilterParams& params);
/// "robust_two_stage_ekf, two_stage_ekf, single_ekf, madgwick", for error messages.
std::string filter_names_list();

/// Sets one field by name from text; the error says what was wrong.
std::optional<std::string> set_param(FilterParams& params, std::string_view name, std::string_view text);
/// Every field as (name, value text), in declaration order: for logging the effective configuration.
std::vector<std::pair<std::string, std::string>> list_params(const FilterParams& params);
/// Every field as (name, help text).
std::vector<std::pair<std::string, std::string>> describe_params(const FilterParams& params);
std::vector<ParamError> validate(const FilterParams& params);

class OrientationFilter {
 public:
  virtual ~OrientationFilter() = default;
  /// Feeds one sample: initialises on the first usable one, skips stamps that are not increasing.
  virtual void update(const ImuSample& sample) = 0;
  /// q_StoE, [w x y z]; identity until initialised().
  [[nodiscard]] virtual Quat orientation() const = 0;
  [[nodiscard]] virtual bool initialised() const = 0;
  /// Forgets everything: the next usable sample initialises again.
  virtual void reset() = 0;
  /// What the last update did and what the filter believes (filter_diagnostics.hpp); the fields a filter
  /// has no notion of keep their defaults.
  [[nodiscard]] virtual FilterDiagnostics diagnostics() const = 0;
};

/// A filter of the kind and tuning in `params`. Validate first: this does not check values.
std::unique_ptr<OrientationFilter> make_filter(const FilterParams& params);

}  // namespace mocap::filters
