// SPDX-License-Identifier: MIT
// Names for the fields of a filter's Params struct, so that tools and the server's YAML loader can set
// any parameter by the name it has in the code, with one table per filter and no second copy of the
// defaults.
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "mocap/filters/conventions.hpp"

namespace mocap::filters {

/// How the corrections of the two stages are restricted to tilt and heading (filters.md).
enum class Decoupling {
  kLiteral,    ///< zero quaternion components of the additive correction (paper eqs. 21, 26)
  kGeometric,  ///< keep the tilt / heading part of the correction as an earth-frame rotation
};

/// A Params field that failed validation, named as in the code and the YAML.
struct ParamError {
  std::string field;
  std::string message;
};

template <class P>
struct ParamField {
  const char* name;  ///< spelled like the member and the YAML key
  const char* help;  ///< unit and meaning, for --help listings
  std::variant<double P::*, bool P::*, Decoupling P::*, EarthFrame P::*> member;
};

/// Parses `text` into the field: reals, booleans (true/false/1/0/on/off), literal/geometric and
/// enu/ned. Returns an error message on a bad value.
std::optional<std::string> parse_into(double& out, std::string_view text);
std::optional<std::string> parse_into(bool& out, std::string_view text);
std::optional<std::string> parse_into(Decoupling& out, std::string_view text);
std::optional<std::string> parse_into(EarthFrame& out, std::string_view text);

std::string format_value(double v);
std::string format_value(bool v);
std::string format_value(Decoupling v);
std::string format_value(EarthFrame v);

/// Sets the field called `name` of `params` from text; an error names the field and what was wrong.
template <class P>
std::optional<std::string> set_param(std::span<const ParamField<P>> fields, P& params, std::string_view name,
                                     std::string_view text) {
  for (const auto& f : fields) {
    if (name != f.name) continue;
    auto error = std::visit([&](auto member) { return parse_into(params.*member, text); }, f.member);
    if (error) return std::string(name) + ": " + *error;
    return std::nullopt;
  }
  std::string known;
  for (const auto& f : fields) known += (known.empty() ? "" : ", ") + std::string(f.name);
  return "unknown parameter '" + std::string(name) + "' (known: " + known + ")";
}

/// The value of the field called `name`, as text, or nullopt for an unknown name.
template <class P>
std::optional<std::string> get_param(std::span<const ParamField<P>> fields, const P& params,
                                     std::string_view name) {
  for (const auto& f : fields) {
    if (name == f.name)
      return std::visit([&](auto member) { return format_value(params.*member); }, f.member);
  }
  return std::nullopt;
}

/// Appends an error for each named real field that is negative or not finite.
template <class P>
void require_non_negative(const P& params, std::span<const ParamField<P>> fields,
                          std::vector<ParamError>& errors) {
  for (const auto& f : fields) {
    if (const auto* member = std::get_if<double P::*>(&f.member)) {
      const double v = params.**member;
      if (!(v >= 0.0) || v == std::numeric_limits<double>::infinity()) {
        errors.push_back({f.name, "must be a finite number >= 0, got " + format_value(v)});
      }
    }
  }
}

}  // namespace mocap::filters
