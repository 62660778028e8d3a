// SPDX-License-Identifier: MIT
#include "mocap/text/names.hpp"

#include <utf8.h>

#include <algorithm>
#include <cstdio>

namespace mocap::text {

namespace {

bool is_control(std::uint32_t code_point) {
  return code_point < 0x20 || (code_point >= 0x7f && code_point < 0xa0);
}

void append_hex(std::string& out, unsigned char byte) {
  char buffer[5];
  std::snprintf(buffer, sizeof buffer, "\\x%02x", byte);
  out += buffer;
}

}  // namespace

std::optional<std::string> name_problem(std::string_view name, std::size_t max_length) {
  if (name.empty()) return "empty";
  if (name.size() >= max_length) return "longer than " + std::to_string(max_length - 1) + " bytes";
  const auto invalid = utf8::find_invalid(name.begin(), name.end());
  if (invalid != name.end()) {
    return "not UTF-8 at byte " + std::to_string(invalid - name.begin());
  }
  for (auto it = name.begin(); it != name.end();) {
    if (is_control(utf8::next(it, name.end()))) return "control character";
  }
  return std::nullopt;
}

std::optional<std::string> partition_problem(std::string_view name) {
  if (auto problem = name_problem(name, kNameLength)) return problem;
  if (name.find_first_of("*?[]\\") != std::string_view::npos) {
    return "a partition name with a wildcard (*?[]\\) would match other partitions too";
  }
  return std::nullopt;
}

std::string escaped(std::string_view text, std::size_t max_bytes) {
  std::string out;
  out.reserve(std::min(text.size(), max_bytes));
  const auto end = text.end();
  const auto limit = text.begin() + static_cast<std::ptrdiff_t>(std::min(text.size(), max_bytes));
  // A character that starts before the limit ends at most 3 bytes after it: no need to look further.
  const auto scan_end = text.begin() + static_cast<std::ptrdiff_t>(std::min(text.size(), max_bytes + 3));
  auto it = text.begin();
  // Characters that start before the limit are shown whole: the text is never cut inside one.
  while (it < limit) {
    // [it, invalid) is valid UTF-8: take it code point by code point; a byte that is not is escaped.
    const auto invalid = utf8::find_invalid(it, scan_end);
    while (it != invalid && it < limit) {
      const auto start = it;
      const std::uint32_t code_point = utf8::unchecked::next(it);
      if (code_point == '\\') {
        out += "\\\\";
      } else if (is_control(code_point)) {
        for (auto byte = start; byte != it; ++byte) append_hex(out, static_cast<unsigned char>(*byte));
      } else {
        out.append(start, it);
      }
    }
    if (it == invalid && it < limit) append_hex(out, static_cast<unsigned char>(*it++));
  }
  return it < end ? out + "..." : out;
}

}  // namespace mocap::text
