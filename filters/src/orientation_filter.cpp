// SPDX-License-Identifier: MIT
#include "mocap/filters/orientation_filter.hpp"

namespace mocap::filters {

namespace {

/// The common diagnostics of a filter: RobustTwoStageEkf has them all, the others only whether they
/// have started.
FilterDiagnostics common_diagnostics(const RobustTwoStageEkf& f) { return f.diagnostics(); }
template <class Filter>
FilterDiagnostics common_diagnostics(const Filter& f) {
  FilterDiagnostics d;
  d.initialising = !f.state().initialised;
  return d;
}

template <class Filter>
class FilterAdapter final : public OrientationFilter {
 public:
  template <class Params>
  explicit FilterAdapter(const Params& params) : filter_(params) {}
  void update(const ImuSample& sample) override { filter_.update(sample); }
  [[nodiscard]] Quat orientation() const override { return filter_.state().q_StoE; }
  [[nodiscard]] bool initialised() const override { return filter_.state().initialised; }
  void reset() override { filter_.reset(); }
  [[nodiscard]] FilterDiagnostics diagnostics() const override { return common_diagnostics(filter_); }

 private:
  Filter filter_;
};

template <std::size_t I = 0>
std::optional<FilterParams> params_by_index(std::size_t index) {
  if constexpr (I < std::variant_size_v<FilterParams>) {
    if (index == I) return FilterParams(std::in_place_index<I>);
    return params_by_index<I + 1>(index);
  } else {
    return std::nullopt;
  }
}

}  // namespace

std::optional<FilterParams> default_params(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kFilterNames); ++i) {
    if (kFilterNames[i] == name) return params_by_index(i);
  }
  return std::nullopt;
}

std::string_view filter_name(const FilterParams& params) { return kFilterNames[params.index()]; }

std::string filter_names_list() {
  std::string out;
  for (auto name : kFilterNames) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

std::optional<std::string> set_param(FilterParams& params, std::string_view name, std::string_view text) {
  return std::visit([&](auto& p) { return set_param<std::decay_t<decltype(p)>>(p.fields(), p, name, text); },
                    params);
}

std::vector<std::pair<std::string, std::string>> list_params(const FilterParams& params) {
  return std::visit(
      [](const auto& p) {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& f : p.fields()) {
          out.emplace_back(f.name, std::visit([&](auto m) { return format_value(p.*m); }, f.member));
        }
        return out;
      },
      params);
}

std::vector<std::pair<std::string, std::string>> describe_params(const FilterParams& params) {
  return std::visit(
      [](const auto& p) {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& f : p.fields()) out.emplace_back(f.name, f.help);
        return out;
      },
      params);
}

std::vector<ParamError> validate(const FilterParams& params) {
  return std::visit([](const auto& p) { return p.validate(); }, params);
}

std::unique_ptr<OrientationFilter> make_filter(const FilterParams& params) {
  struct Maker {
    std::unique_ptr<OrientationFilter> operator()(const RobustTwoStageEkfParams& p) const {
      return std::make_unique<FilterAdapter<RobustTwoStageEkf>>(p);
    }
    std::unique_ptr<OrientationFilter> operator()(const TwoStageEkfParams& p) const {
      return std::make_unique<FilterAdapter<TwoStageEkf>>(p);
    }
    std::unique_ptr<OrientationFilter> operator()(const SingleEkfParams& p) const {
      return std::make_unique<FilterAdapter<SingleEkf>>(p);
    }
    std::unique_ptr<OrientationFilter> operator()(const MadgwickParams& p) const {
      return std::make_unique<FilterAdapter<Madgwick>>(p);
    }
  };
  return std::visit(Maker{}, params);
}

}  // namespace mocap::filters
