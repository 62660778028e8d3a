// SPDX-License-Identifier: MIT
#include "config/scalar_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>
#include <set>
#include <system_error>

namespace mocap::server {

RealParse parse_real(std::string_view s, double& out) {
  static const std::set<std::string_view> kInf = {".inf", ".Inf", ".INF"};
  static const std::set<std::string_view> kNan = {".nan", ".NaN", ".NAN"};
  const bool negative = !s.empty() && s[0] == '-';
  const std::string_view unsigned_part = !s.empty() && (s[0] == '-' || s[0] == '+') ? s.substr(1) : s;
  if (kInf.contains(unsigned_part)) {
    out = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return RealParse::kOk;
  }
  if (kNan.contains(s)) {
    out = std::numeric_limits<double>::quiet_NaN();
    return RealParse::kOk;
  }
  // from_chars also takes inf, nan and infinity, which YAML does not: a number starts with a digit or a dot.
  if (unsigned_part.empty() ||
      !(std::isdigit(static_cast<unsigned char>(unsigned_part[0])) != 0 || unsigned_part[0] == '.')) {
    return RealParse::kNotANumber;
  }
  const std::string_view digits = s[0] == '+' ? unsigned_part : s;  // from_chars takes no '+'
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
  if (ec == std::errc::result_out_of_range) return RealParse::kBeyondDouble;
  return ec == std::errc() && end == digits.data() + digits.size() ? RealParse::kOk : RealParse::kNotANumber;
}

std::optional<long long> parse_integer(std::string_view s, bool& beyond) {
  const std::string_view digits = !s.empty() && s[0] == '+' ? s.substr(1) : s;
  const std::string_view magnitude = !digits.empty() && digits[0] == '-' ? digits.substr(1) : digits;
  if (magnitude.empty() ||
      !std::all_of(magnitude.begin(), magnitude.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  long long v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  beyond = ec == std::errc::result_out_of_range;
  if (ec != std::errc() && !beyond) return std::nullopt;
  return v;
}

bool is_ipv4(std::string_view text) {
  for (int part = 0; part < 4; ++part) {
    const std::size_t dot = text.find('.');
    if ((part < 3) != (dot != std::string_view::npos)) return false;  // exactly three dots
    const std::string_view digits = text.substr(0, dot);
    if (digits.empty() || digits.size() > 3 || (digits.size() > 1 && digits[0] == '0') ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return false;
    }
    int value = 0;
    std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (value > 255) return false;
    text = dot == std::string_view::npos ? std::string_view() : text.substr(dot + 1);
  }
  return true;
}

bool is_guid_prefix(std::string_view text) {
  if (text.size() != 12 * 3 - 1) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool ok = i % 3 == 2 ? text[i] == '.' : std::isxdigit(static_cast<unsigned char>(text[i])) != 0;
    if (!ok) return false;
  }
  return true;
}

}  // namespace mocap::server
