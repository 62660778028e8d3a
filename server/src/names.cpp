// SPDX-License-Identifier: MIT
#include "mocap/server/names.hpp"

#include <utf8.h>

#include <cstdio>

namespace mocap::server {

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

std::string escaped(std::string_view text, std::size_t max_bytes) {
  const bool cut = text.size() > max_bytes;
  if (cut) text = text.substr(0, max_bytes);
  std::string out;
  out.reserve(text.size());
  for (auto it = text.begin(); it != text.end();) {
    // [it, invalid) is valid UTF-8: copy it code point by code point; then escape the one bad byte.
    const auto invalid = utf8::find_invalid(it, text.end());
    while (it != invalid) {
      const auto start = it;
      const std::uint32_t code_point = utf8::unchecked::next(it);
      if (code_point == '\\') {
        out += '\\';
        out += static_cast<char>(code_point);
      } else if (is_control(code_point)) {
        for (auto byte = start; byte != it; ++byte) append_hex(out, static_cast<unsigned char>(*byte));
      } else {
        out.append(start, it);
      }
    }
    if (it != text.end()) append_hex(out, static_cast<unsigned char>(*it++));
  }
  return cut ? out + "..." : out;
}

}  // namespace mocap::server
