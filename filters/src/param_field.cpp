// SPDX-License-Identifier: MIT
#include "mocap/filters/param_field.hpp"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace mocap::filters {

std::optional<std::string> parse_into(double& out, std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    return "expected a finite number, got '" + s + "'";
  }
  out = v;
  return std::nullopt;
}

std::optional<std::string> parse_into(bool& out, std::string_view text) {
  if (text == "true" || text == "1" || text == "on") {
    out = true;
  } else if (text == "false" || text == "0" || text == "off") {
    out = false;
  } else {
    return "expected true or false, got '" + std::string(text) + "'";
  }
  return std::nullopt;
}

std::optional<std::string> parse_into(Decoupling& out, std::string_view text) {
  if (text == "literal") {
    out = Decoupling::kLiteral;
  } else if (text == "geometric") {
    out = Decoupling::kGeometric;
  } else {
    return "expected literal or geometric, got '" + std::string(text) + "'";
  }
  return std::nullopt;
}

std::optional<std::string> parse_into(EarthFrame& out, std::string_view text) {
  if (text == "enu" || text == "ENU") {
    out = EarthFrame::kEnu;
  } else if (text == "ned" || text == "NED") {
    out = EarthFrame::kNed;
  } else {
    return "expected enu or ned, got '" + std::string(text) + "'";
  }
  return std::nullopt;
}

std::string format_value(double v) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), result.ptr);
}
std::string format_value(bool v) { return v ? "true" : "false"; }
std::string format_value(Decoupling v) { return v == Decoupling::kLiteral ? "literal" : "geometric"; }
std::string format_value(EarthFrame v) { return v == EarthFrame::kEnu ? "enu" : "ned"; }

}  // namespace mocap::filters
