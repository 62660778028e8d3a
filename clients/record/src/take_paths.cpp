// SPDX-License-Identifier: MIT
#include "mocap/record/take_paths.hpp"

#include <system_error>

#include "mocap/record/record_file.hpp"
#include "mocap/server/names.hpp"

namespace mocap::record {

std::optional<std::string> file_name_problem(std::string_view name) {
  if (auto problem = server::name_problem(name, server::kNameLength)) return problem;
  if (name.find_first_of("/\\") != std::string_view::npos) return "contains a '/' or '\\'";
  if (name.front() == '.') return "starts with '.'";
  return std::nullopt;
}

TakeFiles take_files(const std::filesystem::path& dir, std::string_view take, std::string_view actor) {
  const auto folder = dir / std::string(take);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw RecordError(folder.string() + ": cannot create the take's folder: " + ec.message());
  for (int n = 1;; ++n) {
    const std::string stem = std::string(actor) + (n == 1 ? "" : "-" + std::to_string(n));
    TakeFiles files{folder / (stem + ".csv"), folder / (stem + ".bvh")};
    if (!std::filesystem::exists(files.csv) && !std::filesystem::exists(files.bvh)) return files;
  }
}

}  // namespace mocap::record
