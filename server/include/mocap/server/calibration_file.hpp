// SPDX-License-Identifier: MIT
// The calibration file: a pose calibration saved by mocapd and loaded at its next start, per sensor id.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "mocap/server/config.hpp"
#include "mocap/server/pose_calibration.hpp"

namespace mocap::server {

/// Writes `calibration` to `path`, creating its directory, atomically and durably: `path` holds the old
/// file or the new one, whole, even after a crash or a power cut. A symlink at `path` is replaced by the
/// file, never written through. Throws std::runtime_error naming the path and the system's reason; no
/// temporary file is left behind.
void save_calibration(const std::filesystem::path& path, const Calibration& calibration);

/// Reads a calibration file: nullopt when there is none; otherwise ConfigErrors (FILE:LINE: KEY: message)
/// for whatever is wrong with it, from a directory or an unreadable file to a bad quaternion, and never
/// another exception.
std::optional<Calibration> load_calibration(const std::filesystem::path& path);
/// The same for the text of a calibration file; `source` names it in errors.
Calibration load_calibration_text(const std::string& text, const std::string& source);

}  // namespace mocap::server
