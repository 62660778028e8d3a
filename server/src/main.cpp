// SPDX-License-Identifier: MIT
// mocapd: CLI, logging and signals. Everything below main reports failures by exceptions.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "dds/daemon.hpp"
#include "mocap/server/config.hpp"

namespace {

mocap::server::Daemon* g_daemon = nullptr;

extern "C" void on_signal(int /*signal*/) {
  if (g_daemon != nullptr) g_daemon->stop();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocapd: inertial motion-capture server over DDS"};
  app.footer(
      "Exit codes: 0 clean stop or valid configuration, 1 bad command line or configuration, 2 a DDS entity "
      "could not be created.");
  app.set_version_flag("--version", std::string("mocapd ") + MOCAP_VERSION);
  std::string config_path;
  bool check_only = false;
  std::string log_level = "info";
  std::optional<int> domain;
  app.add_option("-c,--config", config_path, "YAML configuration (keys: config/README.md)")->required();
  app.add_flag("--check-config", check_only, "validate the configuration, print it and exit (0 = valid)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--domain", domain, "override dds.domain (0..232)")->check(CLI::Range(0, 232));
  std::string calibration_file;
  app.add_option("--calibration-file", calibration_file,
                 "override calibration.file (where calibrations are kept)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A bad command line is a configuration error like a bad file: exit 1 (CLI11's own codes start at 100).
    return app.exit(e) == 0 ? 0 : 1;
  }

  auto logger = spdlog::stderr_color_mt("mocapd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  mocap::server::ServerConfig config;
  try {
    config = mocap::server::load_config(config_path);
  } catch (const mocap::server::ConfigErrors& e) {
    for (const auto& error : e.errors()) std::fprintf(stderr, "%s\n", error.text().c_str());
    std::fprintf(stderr, "%zu error(s) in %s\n", e.errors().size(), config_path.c_str());
    return 1;
  }
  if (domain) config.domain = *domain;
  if (!calibration_file.empty())
    config.calibration.file = std::filesystem::absolute(calibration_file).string();
  for (const auto& line : mocap::server::describe_config(config)) spdlog::info("config: {}", line);
  if (check_only) {
    std::fprintf(stdout, "%s: configuration ok (%zu segments)\n", config_path.c_str(),
                 config.skeleton.segments.size());
    return 0;
  }

  std::unique_ptr<mocap::server::Daemon> daemon;
  try {
    daemon = std::make_unique<mocap::server::Daemon>(config);
  } catch (const std::exception& e) {
    spdlog::critical("cannot start: {}", e.what());
    return 2;
  }
  g_daemon = daemon.get();
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  spdlog::info("running: {} segments on domain {} ({})", config.skeleton.segments.size(), config.domain,
               mocap::dds::to_string(config.transport.kind));
  daemon->run();
  g_daemon = nullptr;
  daemon.reset();
  spdlog::info("stopped");
  return 0;
}
