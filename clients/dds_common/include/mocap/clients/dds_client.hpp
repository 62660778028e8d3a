// SPDX-License-Identifier: MIT
// What the DDS clients share: the --config/--domain options (QoS and transport come from the same YAML
// as mocapd's, the one source of truth), the wire conversions, and SIGINT/SIGTERM as a stop flag.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "ImuSample.h"
#include "SegmentState.h"
#include "ServerStatus.h"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"

namespace mocap::clients {

struct DdsOptions {
  std::string config_path;
  std::optional<int> domain;

  /// Adds --config and --domain to `app`.
  void add_to(CLI::App& app);
  /// The configuration named by --config (built-in defaults without it), with --domain applied.
  /// Throws server::ConfigErrors.
  [[nodiscard]] server::ServerConfig load() const;
};

mocap::ImuSample to_wire(const std::string& sensor_id, std::uint32_t seq, const filters::ImuSample& sample);
filters::Quat orientation_of(const mocap::SegmentState& state);
/// "initialising", "ok" or "stale".
const char* to_string(mocap::SegmentHealth health);
/// "none", "hold_pose", "await_bend", "done" or "failed".
const char* to_string(mocap::CalibrationState state);

/// Parses the command line. Returns the exit code when the program should stop at once: 0 after --help,
/// 1 after a bad command line (CLI11's own codes are not documented anywhere, 1 is); nullopt otherwise.
[[nodiscard]] std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

/// --rate of the publishing clients (mocap-replay, mocap-sim): `realtime` = 1, `max` = 0 (no pacing),
/// otherwise a positive factor on the recorded or simulated pace; nullopt for anything else.
[[nodiscard]] std::optional<double> parse_pace(const std::string& text);
/// CLI11 check for an option parsed by parse_pace.
[[nodiscard]] CLI::Validator pace_validator();

/// SIGINT, SIGTERM and SIGHUP set a flag instead of killing the process, so clients can finish their
/// files (SIGHUP: the terminal of an interactive recording was closed).
void install_stop_signals();
[[nodiscard]] bool stop_requested();

}  // namespace mocap::clients
