// SPDX-License-Identifier: MIT
// The exit codes of every mocap program, mocapd and the clients alike: one meaning per number. The README
// lists the same table, and every --help ends with it (command_line.hpp).
#pragma once

namespace mocap::program {

/// Done: everything asked for happened (also after a stop by SIGINT/SIGTERM, which drains first).
inline constexpr int kExitOk = 0;
/// Bad command line: an unknown option, a bad value, a missing argument.
inline constexpr int kExitUsage = 1;
/// Configuration or input file invalid or unreadable: the YAML, a trial CSV, a calibration file.
inline constexpr int kExitConfig = 2;
/// Runtime error: a DDS entity cannot be created, a file cannot be written, a port cannot be listened on.
inline constexpr int kExitRuntime = 3;
/// Timed out or nothing matched: no reader, writer or daemon answered within --timeout.
inline constexpr int kExitTimeout = 4;
/// Incomplete: stopped before everything was delivered, acknowledged or written.
inline constexpr int kExitIncomplete = 5;
/// Refused: the daemon answered no (a command rejected, a calibration failed or not saved).
inline constexpr int kExitRefused = 6;
/// A second SIGINT/SIGTERM/SIGQUIT (or SIGHUP in a client) while draining exits at once with 128 + the
/// signal number, as a shell reports a process killed by it.
inline constexpr int kExitSignalBase = 128;

/// The table above as the closing paragraph of --help.
inline constexpr const char* kExitCodeHelp =
    "Exit codes (every mocap program): 0 done, 1 bad command line, 2 configuration or input file invalid, "
    "3 runtime or DDS error, 4 timed out or nothing matched, 5 incomplete (not all delivered or written), "
    "6 refused by the daemon, 128+N a second signal N during the drain.";

}  // namespace mocap::program
