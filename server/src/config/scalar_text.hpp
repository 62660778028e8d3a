// SPDX-License-Identifier: MIT
// Numbers and addresses as a configuration spells them, checked without YAML.
#pragma once

#include <optional>
#include <string_view>

namespace mocap::server {

/// A real in YAML's spelling: decimal, or [-+].inf and .nan in their three cases.
enum class RealParse { kOk, kNotANumber, kBeyondDouble };
RealParse parse_real(std::string_view s, double& out);

/// A decimal integer with an optional sign; nullopt when it is not one, `beyond` when it is too large.
std::optional<long long> parse_integer(std::string_view s, bool& beyond);

/// Four dot-separated parts of 1 to 3 digits, each at most 255 and without a leading zero (which some
/// parsers read as octal).
bool is_ipv4(std::string_view text);

/// Twelve hex bytes separated by dots, as fast-discovery-server prints its GUID prefix.
bool is_guid_prefix(std::string_view text);

}  // namespace mocap::server
