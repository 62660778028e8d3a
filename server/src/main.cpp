// SPDX-License-Identifier: MIT
// mocapd: CLI, logging and signals. Everything below main reports failures by exceptions.
#include <poll.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "dds/daemon.hpp"
#include "mocap/program/command_line.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "mocap/server/config.hpp"
#include "service_notify.hpp"

namespace program = mocap::program;

int main(int argc, char** argv) {
  CLI::App app{"mocapd: inertial motion-capture server over DDS"};
  program::add_conventions(
      app, "mocapd",
      "SIGINT/SIGTERM/SIGQUIT: drain what was received, publish it and exit 0. SIGHUP is "
      "logged; mocapd keeps running.");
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
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;

  auto logger = spdlog::stderr_color_mt("mocapd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  mocap::server::ServerConfig config;
  try {
    config = mocap::server::load_config(config_path);
  } catch (const mocap::server::ConfigErrors& e) {
    for (const auto& error : e.errors()) std::fprintf(stderr, "%s\n", error.text().c_str());
    std::fprintf(stderr, "%zu error(s) in %s\n", e.errors().size(), config_path.c_str());
    return program::kExitConfig;
  }
  if (domain) config.domain = *domain;
  if (!calibration_file.empty())
    config.calibration.file = std::filesystem::absolute(calibration_file).string();
  for (const auto& line : mocap::server::describe_config(config)) spdlog::info("config: {}", line);
  if (check_only) {
    std::fprintf(stdout, "%s: configuration ok (%zu segments)\n", config_path.c_str(),
                 config.skeleton.segments.size());
    return program::kExitOk;
  }

  program::install_stop_signals(program::HangupAction::kRecord);
  std::unique_ptr<mocap::server::Daemon> daemon;
  try {
    daemon = std::make_unique<mocap::server::Daemon>(config);
    daemon->start();
  } catch (const std::exception& e) {
    spdlog::critical("cannot start: {}", e.what());
    return program::kExitRuntime;
  }
  const std::string running =
      fmt::format("running: {} segments on domain {} ({})", config.skeleton.segments.size(), config.domain,
                  mocap::dds::to_string(config.transport.kind));
  spdlog::info("{}", running);
  mocap::server::ServiceNotify service;
  service.ready(running);
  std::uint64_t hangups_seen = 0;
  pollfd wake{program::stop_fd(), POLLIN, 0};
  while (!program::stop_requested()) {
    poll(&wake, 1, service.wait_ms());  // EINTR or a byte: a signal arrived; 0: a keep-alive is due
    service.keep_alive();
    program::drain_stop_fd();
    if (const auto hangups = program::hangups(); hangups != hangups_seen) {
      hangups_seen = hangups;
      spdlog::info("SIGHUP: configuration reload is not supported yet; still running");
    }
  }
  service.stopping();
  daemon->stop();
  daemon.reset();
  spdlog::info("stopped");
  return program::kExitOk;
}
