// SPDX-License-Identifier: MIT
// The calibration file: a pose calibration saved by mocapd and loaded at its next start, per sensor id.
#pragma once

#include <filesystem>
#include <optional>

#include "mocap/server/pose_calibration.hpp"

namespace mocap::server {

/// Writes `calibration` to `path`, creating its directory, through a temporary file renamed over it so
/// that a crash never leaves half a file. Throws std::runtime_error naming the path.
void save_calibration(const std::filesystem::path& path, const Calibration& calibration);

/// Reads a calibration file: nullopt when there is none; ConfigErrors (FILE:LINE: KEY: message) when it
/// is malformed.
std::optional<Calibration> load_calibration(const std::filesystem::path& path);

}  // namespace mocap::server
