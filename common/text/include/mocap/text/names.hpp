// SPDX-License-Identifier: MIT
// Names that arrive from the network (sensor ids, actors, servers, command arguments) are hostile until
// checked: bounded, valid UTF-8, no control characters. Whatever is shown to people (logs, terminal tables,
// JSON, status messages) goes through escaped(), so no name can break a log line, a terminal or an encoder.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace mocap::text {

/// The wire bound of a name (NAME_LENGTH in idl/mocap/Common.idl; mocap/wire checks that they agree).
inline constexpr std::size_t kNameLength = 64;

/// Why `name` is not usable as a name, or nullopt. `max_length` is the wire bound (NAME_LENGTH): a name of
/// that many bytes may have been cut by the receiver, so only shorter ones pass.
[[nodiscard]] std::optional<std::string> name_problem(std::string_view name, std::size_t max_length);

/// Why `name` is not usable as a DDS partition (dds.partition, --partition), or nullopt: a name as above, and
/// without DDS's wildcard characters `*?[]\`, which would match other studios' partitions too.
[[nodiscard]] std::optional<std::string> partition_problem(std::string_view name);

/// `text` safe to print and to encode as JSON: valid UTF-8 stays as it is, except that control characters
/// (C0, DEL, C1) and bytes that are not UTF-8 become \xNN and a backslash becomes \\ (so an escape can
/// always be told from text); at most `max_bytes` of the input are shown (then "...").
[[nodiscard]] std::string escaped(std::string_view text, std::size_t max_bytes = 256);

}  // namespace mocap::text
