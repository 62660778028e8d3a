// SPDX-License-Identifier: MIT
#include "mocap/program/command_line.hpp"

#include "mocap/program/exit_codes.hpp"
#include "version_info.hpp"

namespace mocap::program {

std::string version_text(const std::string& program) {
  return program + " " + kProjectVersion + " (git " + kGitDescribe + "), " + kFastDdsVersion;
}

void add_conventions(CLI::App& app, const std::string& program, const std::string& about) {
  app.set_version_flag("--version", version_text(program), "print the version and exit");
  app.footer(about.empty() ? std::string(kExitCodeHelp) : about + "\n\n" + kExitCodeHelp);
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (naming the option) and returns 0 for --help/--version; its own non-zero
    // codes are not part of our table.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

}  // namespace mocap::program
