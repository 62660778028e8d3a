// SPDX-License-Identifier: MIT
// The command-line conventions of every mocap program: --version, the exit-code table at the end of --help,
// and one mapping of CLI11's parse errors onto kExitUsage.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace mocap::program {

/// "mocap-echo 0.1.0 (git v0.1.0-12-g90ac648), Fast DDS 2.9.1": the project version, `git describe` of the
/// tree it was built from, and the Fast DDS it was built against ("without Fast DDS" for offline builds).
[[nodiscard]] std::string version_text(const std::string& program);

/// Adds --version (prints version_text and exits 0) and makes --help end with `about` (may be empty) and
/// the exit-code table. Call before adding the program's own options.
void add_conventions(CLI::App& app, const std::string& program, const std::string& about = {});

/// Parses the command line: the exit code when the program should stop at once (0 after --help or
/// --version, kExitUsage after a bad command line, with CLI11's message naming the problem), nullopt to go
/// on.
[[nodiscard]] std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

}  // namespace mocap::program
