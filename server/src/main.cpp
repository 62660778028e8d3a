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
#include "mocap/server/config_reload.hpp"
#include "mocap/server/partition_option.hpp"
#include "service_notify.hpp"

namespace program = mocap::program;

namespace {

/// SIGHUP: the file again; what may change while running goes to the daemon, the rest is logged as
/// needing a restart. A file with errors changes nothing.
template <class Load>
void reload(mocap::server::ServerConfig& running, const Load& load, mocap::server::Daemon& daemon) {
  mocap::server::ServerConfig loaded;
  try {
    loaded = load();
  } catch (const mocap::server::ConfigErrors& e) {
    for (const auto& error : e.errors()) spdlog::error("reload: {}", error.text());
    spdlog::error("reload: {} error(s); the running configuration stays", e.errors().size());
    return;
  } catch (const std::exception& e) {
    spdlog::error("reload: {}; the running configuration stays", e.what());
    return;
  }
  const auto plan = mocap::server::plan_reload(running, loaded);
  for (const auto& line : plan.applied) spdlog::info("reload: applied {}", line);
  for (const auto& line : plan.need_restart) spdlog::warn("reload: needs a restart: {}", line);
  if (plan.applied.empty() && plan.need_restart.empty()) spdlog::info("reload: nothing changed");
  if (plan.applied.empty()) return;
  spdlog::set_level(spdlog::level::from_str(plan.config.log_level));
  daemon.reload(plan.config);
  running = plan.config;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocapd: inertial motion-capture server over DDS"};
  program::add_conventions(
      app, "mocapd",
      "SIGINT/SIGTERM/SIGQUIT: drain what was received, publish it and exit 0. SIGHUP: read the "
      "configuration again and apply what can change while running (log level, ingest limits, "
      "stale_after_s, filter parameters); the log names every change and what needs a restart.");
  std::string config_path;
  bool check_only = false;
  std::optional<std::string> log_level;
  std::optional<int> domain;
  app.add_option("-c,--config", config_path, "YAML configuration (keys: config/README.md)")->required();
  app.add_flag("--check-config", check_only, "validate the configuration, print it and exit (0 = valid)");
  app.add_option("--log-level", log_level,
                 "trace, debug, info, warn, error, critical or off (overrides server.log_level)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--domain", domain, "override dds.domain (0..232)")->check(CLI::Range(0, 232));
  std::optional<std::string> partition;
  mocap::server::add_partition_option(app, partition);
  std::string calibration_file;
  app.add_option("--calibration-file", calibration_file,
                 "override calibration.file (where calibrations are kept)");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;

  auto logger = spdlog::stderr_color_mt("mocapd");
  spdlog::set_default_logger(logger);
  // The file with the command line's overrides: at the start and at every SIGHUP.
  const auto load = [&] {
    mocap::server::ServerConfig c = mocap::server::load_config(config_path);
    if (domain) c.domain = *domain;
    if (partition) c.transport.partition = *partition;
    if (!calibration_file.empty()) {
      if (c.actors.size() != 1) {
        throw mocap::server::ConfigErrors(
            {{config_path, 0, "calibration.file",
              "--calibration-file names one file, and the configuration has " +
                  std::to_string(c.actors.size()) + " actors: set each actor's calibration.file"}});
      }
      c.actors.front().calibration.file = std::filesystem::absolute(calibration_file).string();
    }
    if (log_level) c.log_level = *log_level;
    return c;
  };
  mocap::server::ServerConfig config;
  try {
    config = load();
  } catch (const mocap::server::ConfigErrors& e) {
    for (const auto& error : e.errors()) std::fprintf(stderr, "%s\n", error.text().c_str());
    std::fprintf(stderr, "%zu error(s) in %s\n", e.errors().size(), config_path.c_str());
    return program::kExitConfig;
  }
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  std::size_t segments = 0;
  for (const auto& actor : config.actors) segments += actor.skeleton.segments.size();
  for (const auto& line : mocap::server::describe_config(config)) spdlog::info("config: {}", line);
  if (check_only) {
    std::fprintf(stdout, "%s: configuration ok (%zu segments, %zu actor(s))\n", config_path.c_str(), segments,
                 config.actors.size());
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
      fmt::format("running: {} segments on domain {} ({}), {} actor(s)", segments, config.domain,
                  mocap::dds::to_string(config.transport.kind), config.actors.size());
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
      reload(config, load, *daemon);
    }
  }
  service.stopping();
  daemon->stop();
  daemon.reset();
  spdlog::info("stopped");
  return program::kExitOk;
}
