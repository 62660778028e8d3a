// SPDX-License-Identifier: MIT
// Choosing and configuring filters by name: default_params, set_param, validate and make_filter.
#include "mocap/filters/orientation_filter.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>
#include <vector>

#include "filter_checks.hpp"
#include "filter_runs.hpp"

namespace mocap::filters {
namespace {

/// The concrete class behind each Params type this test knows; kinds added later are covered by the
/// name-driven tests but not by the output comparison.
template <class P>
struct ConcreteFilter;
template <>
struct ConcreteFilter<RobustTwoStageEkfParams> {
  using type = RobustTwoStageEkf;
};
template <>
struct ConcreteFilter<TwoStageEkfParams> {
  using type = TwoStageEkf;
};
template <>
struct ConcreteFilter<SingleEkfParams> {
  using type = SingleEkf;
};
template <>
struct ConcreteFilter<MadgwickParams> {
  using type = Madgwick;
};

FilterParams params_for(std::string_view name) {
  const std::optional<FilterParams> params = default_params(name);
  EXPECT_TRUE(params.has_value()) << name;
  return params.value_or(FilterParams{});
}

bool contains(const std::string& text, std::string_view part) { return text.find(part) != std::string::npos; }

/// The value text list_params reports for `field`.
std::string value_of(const FilterParams& params, std::string_view field) {
  for (const auto& [name, value] : list_params(params)) {
    if (name == field) return value;
  }
  ADD_FAILURE() << "no field " << field;
  return {};
}

TEST(DefaultParams, ExistForEveryNameAndKnowTheirName) {
  ASSERT_GE(std::size(kFilterNames), 3u);
  for (std::string_view name : kFilterNames) {
    const FilterParams params = params_for(name);
    EXPECT_EQ(filter_name(params), name);
    EXPECT_TRUE(validate(params).empty()) << name << "'s defaults must be valid";
    EXPECT_FALSE(list_params(params).empty());
    EXPECT_EQ(describe_params(params).size(), list_params(params).size());
    EXPECT_TRUE(contains(filter_names_list(), name));
  }
}

TEST(DefaultParams, AreTheStructDefaults) {
  EXPECT_EQ(list_params(params_for("two_stage_ekf")), list_params(FilterParams(TwoStageEkfParams{})));
  EXPECT_EQ(list_params(params_for("single_ekf")), list_params(FilterParams(SingleEkfParams{})));
  EXPECT_EQ(list_params(params_for("madgwick")), list_params(FilterParams(MadgwickParams{})));
}

TEST(DefaultParams, UnknownNameIsNullopt) {
  for (std::string_view name : {"", "kalman", "Two_Stage_EKF", "madgwick ", "two_stage"}) {
    EXPECT_FALSE(default_params(name).has_value()) << "'" << name << "'";
  }
}

TEST(SetParam, ParsesEachKindOfValue) {
  FilterParams params = params_for("two_stage_ekf");
  EXPECT_EQ(set_param(params, "gyro_noise", "0.25"), std::nullopt);
  EXPECT_EQ(std::get<TwoStageEkfParams>(params).gyro_noise, 0.25);
  EXPECT_EQ(set_param(params, "k_a", "1e-3"), std::nullopt);
  EXPECT_EQ(std::get<TwoStageEkfParams>(params).k_a, 1e-3);
  EXPECT_EQ(set_param(params, "decoupling", "literal"), std::nullopt);
  EXPECT_EQ(std::get<TwoStageEkfParams>(params).decoupling, Decoupling::kLiteral);
  EXPECT_EQ(set_param(params, "earth_frame", "ned"), std::nullopt);
  EXPECT_EQ(std::get<TwoStageEkfParams>(params).earth_frame, EarthFrame::kNed);
  EXPECT_EQ(value_of(params, "gyro_noise"), "0.25");
  EXPECT_EQ(value_of(params, "decoupling"), "literal");
  EXPECT_EQ(value_of(params, "earth_frame"), "ned");

  FilterParams madgwick = params_for("madgwick");
  EXPECT_EQ(set_param(madgwick, "beta", "0.033"), std::nullopt);
  EXPECT_EQ(std::get<MadgwickParams>(madgwick).beta, 0.033);
}

TEST(SetParam, EveryListedFieldAcceptsItsOwnValueText) {
  for (std::string_view name : kFilterNames) {
    FilterParams params = params_for(name);
    const auto before = list_params(params);
    for (const auto& [field, value] : before) {
      EXPECT_EQ(set_param(params, field, value), std::nullopt) << name << "." << field << " = " << value;
    }
    EXPECT_EQ(list_params(params), before);
  }
}

TEST(SetParam, RejectsUnknownNamesListingTheKnownOnes) {
  FilterParams params = params_for("single_ekf");
  const std::optional<std::string> error = set_param(params, "no_such_field", "1");
  ASSERT_TRUE(error.has_value());
  EXPECT_TRUE(contains(*error, "no_such_field")) << *error;
  EXPECT_TRUE(contains(*error, "gyro_noise")) << *error;
  // A field of another filter is unknown here.
  EXPECT_TRUE(set_param(params, "beta", "0.1").has_value());
}

TEST(SetParam, RejectsBadValuesNamingTheFieldAndLeavesItAlone) {
  struct Case {
    const char* filter;
    const char* field;
    const char* text;
  };
  for (const Case& c :
       {Case{"two_stage_ekf", "gyro_noise", "abc"}, Case{"two_stage_ekf", "gyro_noise", ""},
        Case{"two_stage_ekf", "gyro_noise", "0.1x"}, Case{"two_stage_ekf", "gyro_noise", "nan"},
        Case{"two_stage_ekf", "k_a", "inf"}, Case{"two_stage_ekf", "gravity", "1e999"},
        Case{"two_stage_ekf", "decoupling", "sideways"}, Case{"single_ekf", "earth_frame", "up"},
        Case{"madgwick", "beta", "fast"}}) {
    FilterParams params = params_for(c.filter);
    const std::string before = value_of(params, c.field);
    const std::optional<std::string> error = set_param(params, c.field, c.text);
    ASSERT_TRUE(error.has_value()) << c.field << " = '" << c.text << "'";
    EXPECT_TRUE(error->starts_with(c.field)) << *error;
    EXPECT_EQ(value_of(params, c.field), before);
  }
}

TEST(Validate, FlagsEveryNegativeRealFieldByName) {
  for (std::string_view name : kFilterNames) {
    for (const auto& [field, value] : list_params(params_for(name))) {
      FilterParams params = params_for(name);
      if (set_param(params, field, "-0.5").has_value()) continue;  // not a real-valued field
      bool named = false;
      for (const ParamError& e : validate(params)) named = named || e.field == field;
      EXPECT_TRUE(named) << name << "." << field << " = -0.5 passed validation";
    }
  }
}

TEST(Validate, FlagsZeroMeasurementNoise) {
  FilterParams params = params_for("two_stage_ekf");
  ASSERT_EQ(set_param(params, "mag_noise", "0"), std::nullopt);
  const std::vector<ParamError> errors = validate(params);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.front().field, "mag_noise");
}

/// The view's fields are the robust filter's own; the other filters report only whether they started.
void expect_same_diagnostics(const FilterDiagnostics& view, const RobustTwoStageEkf& f) {
  const RobustTwoStageEkfDiagnostics& d = f.diagnostics();
  EXPECT_EQ(view.initialising, d.initialising);
  EXPECT_EQ(view.at_rest, d.at_rest);
  EXPECT_EQ(view.accel_gated, d.accel_gated);
  EXPECT_EQ(view.mag_rejected, d.mag_rejected);
  EXPECT_EQ(view.heading_initialised, d.heading_initialised);
  EXPECT_TRUE(view.bias_estimated);
  EXPECT_EQ(view.gyr_bias_S, f.state().gyr_bias_S);
  EXPECT_EQ(view.gyr_bias_sigma, d.gyr_bias_sigma);
  EXPECT_EQ(view.accel_innovation, d.accel_innovation);
  EXPECT_EQ(view.heading_innovation, d.heading_innovation);
  EXPECT_EQ(view.mag_norm_ratio, d.mag_norm_ratio);
  EXPECT_EQ(view.mag_dip_error, d.mag_dip_error);
}
template <class Filter>
void expect_same_diagnostics(const FilterDiagnostics& view, const Filter& f) {
  EXPECT_EQ(view.initialising, !f.state().initialised);
  EXPECT_FALSE(view.bias_estimated);
}

// Found by imu_sample_fuzz: finite magnetometer components whose squared length overflows a double. Every
// filter takes such a field as absent and keeps a finite unit orientation.
TEST(MakeFilter, AFieldWhoseLengthOverflowsIsAbsentForEveryFilter) {
  ImuSample sample;
  sample.acc_S = Eigen::Vector3d(0.0, 0.0, 9.81);
  sample.mag_S = Eigen::Vector3d(1.7e308, 0.0, -1.7e308);
  EXPECT_FALSE(sample.has_mag());
  for (std::string_view name : kFilterNames) {
    const auto filter = make_filter(params_for(name));
    for (int i = 0; i < 3; ++i) {
      sample.stamp_ns = 1'000'000'000 + i * 10'000'000;
      filter->update(sample);
      const Quat q = filter->orientation();
      ASSERT_TRUE(q.allFinite() && std::abs(q.norm() - 1.0) < 1e-9) << name << " sample " << i;
    }
  }
}

TEST(MakeFilter, OutputEqualsTheConcreteClass) {
  const test::SimulatedTrace trace = test::noisy_wobble_trace(5.0);
  for (std::string_view name : kFilterNames) {
    FilterParams params = params_for(name);
    // Off-default values, so that a filter built from default Params would not pass by accident.
    if (name == "two_stage_ekf") {
      ASSERT_EQ(set_param(params, "decoupling", "literal"), std::nullopt);
    }
    if (name == "madgwick") {
      ASSERT_EQ(set_param(params, "beta", "0.3"), std::nullopt);
    }
    if (name == "single_ekf") {
      ASSERT_EQ(set_param(params, "k_a", "0.2"), std::nullopt);
    }
    std::visit(
        [&](const auto& p) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (requires { typename ConcreteFilter<P>::type; }) {
            typename ConcreteFilter<P>::type concrete(p);
            const std::unique_ptr<OrientationFilter> chosen = make_filter(params);
            ASSERT_NE(chosen, nullptr);
            EXPECT_FALSE(chosen->initialised());
            for (const ImuSample& s : trace.samples) {
              concrete.update(s);
              chosen->update(s);
              const Quat a = chosen->orientation(), b = concrete.state().q_StoE;
              for (int c = 0; c < 4; ++c) ASSERT_EQ(a(c), b(c)) << name << " at stamp " << s.stamp_ns;
              expect_same_diagnostics(chosen->diagnostics(), concrete);
            }
            EXPECT_TRUE(chosen->initialised());
            chosen->reset();
            EXPECT_FALSE(chosen->initialised());
          } else {
            EXPECT_NE(make_filter(params), nullptr) << name;
          }
        },
        params);
  }
}

}  // namespace
}  // namespace mocap::filters
