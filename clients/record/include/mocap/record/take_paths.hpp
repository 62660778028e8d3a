// SPDX-License-Identifier: MIT
// Where a take goes: <dir>/<take>/<actor>.csv and .bvh. Take names arrive from the network (a
// mocap-command on any host) and actor names from the configuration; neither may leave the output folder.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace mocap::record {

/// Why `name` cannot name a file or folder of a take, or nullopt: the rules of names on the wire
/// (text::name_problem) and none of `/`, `\`, a leading `.`, or a name that is only dots.
[[nodiscard]] std::optional<std::string> file_name_problem(std::string_view name);

/// The two files of one actor in one take.
struct TakeFiles {
  std::filesystem::path csv;
  std::filesystem::path bvh;
};

/// <dir>/<take>/ (created) and, in it, the first of <actor>.{csv,bvh}, <actor>-2.{csv,bvh}, ... of which
/// neither file exists yet: a take recorded twice under one name keeps both. The CSV is created here (empty,
/// atomically), which claims the name: recorders started by one command never share a file. `take` and
/// `actor` must have passed file_name_problem. Throws RecordError when the folder or the file cannot be
/// created.
[[nodiscard]] TakeFiles take_files(const std::filesystem::path& dir, std::string_view take,
                                   std::string_view actor);

}  // namespace mocap::record
