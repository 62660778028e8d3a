// SPDX-License-Identifier: MIT
// libFuzzer: load_calibration_text on arbitrary bytes. It must end in a calibration or in well-formed
// ConfigErrors; and a calibration it accepts must survive save_calibration and load_calibration
// unchanged (whatever sensor ids and pose names it holds).
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "fuzz_checks.hpp"
#include "mocap/server/calibration_file.hpp"

namespace {

using mocap::fuzz::require;

/// This process's file for the round trip, removed at exit.
const std::filesystem::path& round_trip_path() {
  static const struct Dir {
    std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                ("mocap_calibration_file_fuzz_" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(dir); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } dir;
  static const std::filesystem::path path = dir.dir / "calibration.yaml";
  return path;
}

void check_round_trip(const mocap::server::Calibration& c) {
  mocap::server::save_calibration(round_trip_path(), c);
  std::optional<mocap::server::Calibration> back;
  try {
    back = mocap::server::load_calibration(round_trip_path());
  } catch (const mocap::server::ConfigErrors& e) {
    std::fprintf(stderr, "%s\n", e.what());
    require(false, "the file save_calibration wrote does not load");
  }
  require(back.has_value(), "the saved file is gone");
  require(back->pose == c.pose, "the pose changed on the round trip");
  require(std::abs(back->heading_rad - c.heading_rad) <= 1e-12, "the heading changed on the round trip");
  require(back->mountings.size() == c.mountings.size(), "mountings lost on the round trip");
  for (const auto& [id, q] : c.mountings) {
    const auto it = back->mountings.find(id);
    require(it != back->mountings.end(), "a sensor id changed on the round trip");
    require((it->second - q).norm() <= 1e-15, "a mounting changed on the round trip");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = mocap::server::load_calibration_text(text, "fuzz.yaml");
    require(std::isfinite(c.heading_rad), "a non-finite heading");
    for (const auto& [id, q] : c.mountings)
      require(std::abs(q.norm() - 1.0) <= 1e-6, "a mounting of norm != 1");
    check_round_trip(c);
  } catch (const mocap::server::ConfigErrors& e) {
    mocap::fuzz::require_well_formed(e, "fuzz.yaml");
  }
  return 0;
}
