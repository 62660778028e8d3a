// SPDX-License-Identifier: MIT
// mocap-command: sends one command to a mocapd (mocap/command) and reports what the daemon made of it
// from its status (mocap/status); `calibrate` waits until the calibration is done or has failed.
#include <chrono>
#include <cstdio>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include "CommandPubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/dds/wire.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace {

using Clock = std::chrono::steady_clock;

namespace program = mocap::program;

/// The newest status of `server`, if one arrived.
std::optional<mocap::ServerStatus> take_status(fdds::DataReader& reader, const std::string& server) {
  std::optional<mocap::ServerStatus> newest;
  mocap::ServerStatus status;
  fdds::SampleInfo info;
  while (reader.take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data && status.server() == server) newest = status;
  }
  return newest;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mocap-command: send a command to mocapd and report its outcome"};
  program::add_conventions(app, "mocap-command",
                           "Exits 0 when the daemon did it (calibrate: the calibration is done), 4 when no "
                           "daemon answered or the calibration did not finish within --timeout, 6 when the "
                           "daemon refused the command or the calibration failed, 5 when a signal stopped it "
                           "before the daemon had "
                           "answered or finished.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  std::string server;
  double timeout_s = 40.0;
  app.add_option("--server", server, "ServerStatus.server of the daemon (default: the config's server.name)");
  app.add_option("--timeout", timeout_s, "seconds to wait for the daemon's answer and the calibration")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  auto* calibrate = app.add_subcommand(
      "calibrate", "pose calibration: hold the pose still, then bend the knees; waits for the result");
  std::string pose;
  calibrate->add_option("--pose", pose,
                        "npose, or a pose of the config's calibration.poses (default: its pose)");
  bool no_wait = false;
  calibrate->add_flag("--no-wait", no_wait, "return once the daemon accepted the command");
  app.add_subcommand("reset-heading", "turn the skeleton frame about up so the pelvis faces +x (yaw only)");
  app.add_subcommand("status", "print the calibration state and each sensor's rate and flags");
  app.require_subcommand(1);
  if (auto code = program::parse_command_line(app, argc, argv)) return *code;
  program::install_stop_signals();

  mocap::server::ServerConfig config;
  try {
    config = dds_options.load();
  } catch (const mocap::server::ConfigErrors& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return program::kExitConfig;
  }
  if (server.empty()) server = config.name;
  const std::string action = app.get_subcommands().front()->get_name();
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  try {
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-command");
    auto* statuses = participant.make_reader<mocap::ServerStatusPubSubType>(mocap::dds::kStatusTopic,
                                                                            config.topics.status);
    if (action == "status") {
      while (Clock::now() < deadline && !program::stop_requested()) {
        if (auto s = take_status(*statuses, server)) {
          std::printf("%s: calibration %s: %s\n", server.c_str(), mocap::server::to_string(s->calibration()),
                      s->calibration_message().c_str());
          for (const auto& sensor : s->sensors()) {
            std::printf("  %-10s %-12s %7.1f Hz%s%s\n", sensor.sensor_id().c_str(), sensor.segment().c_str(),
                        sensor.rate_hz(), sensor.stale() ? "  stale" : "",
                        sensor.calibrated() ? "  calibrated" : "");
          }
          return program::kExitOk;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      std::fprintf(stderr, "no status from '%s' on domain %d within %.0f s\n", server.c_str(), config.domain,
                   timeout_s);
      return program::kExitTimeout;
    }

    auto* writer =
        participant.make_writer<mocap::CommandPubSubType>(mocap::dds::kCommandTopic, config.topics.command);
    if (!mocap::dds::wait_for_readers(
            *writer, 1, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()))) {
      std::fprintf(stderr, "no daemon reads %s on domain %d within %.0f s\n", mocap::dds::kCommandTopic,
                   config.domain, timeout_s);
      return program::kExitTimeout;
    }
    mocap::Command command;
    command.server(server);
    command.id(std::random_device{}() | 1U);
    command.kind(action == "calibrate" ? mocap::COMMAND_CALIBRATE_POSE : mocap::COMMAND_RESET_HEADING);
    command.argument(pose);
    // Matching is not symmetric: retry until the daemon's status echoes the id.
    bool answered = false;
    std::string last_message;
    auto next_send = Clock::now();
    while (Clock::now() < deadline && !program::stop_requested()) {
      if (!answered && Clock::now() >= next_send) {
        writer->write(&command);
        next_send = Clock::now() + std::chrono::seconds(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      const auto s = take_status(*statuses, server);
      if (!s || s->last_command_id() != command.id()) continue;
      if (!answered) {
        answered = true;
        std::printf("%s: %s\n", action.c_str(), s->last_command_result().c_str());
        if (s->last_command_result() != "accepted") return program::kExitRefused;
        if (action != "calibrate" || no_wait) return program::kExitOk;
      }
      if (s->calibration_message() != last_message) {
        last_message = s->calibration_message();
        std::printf("calibration %s: %s\n", mocap::server::to_string(s->calibration()), last_message.c_str());
        std::fflush(stdout);
      }
      if (s->calibration() == mocap::CALIBRATION_DONE) return program::kExitOk;
      if (s->calibration() == mocap::CALIBRATION_FAILED) return program::kExitRefused;
    }
    if (program::stop_requested()) {
      std::fprintf(stderr, "mocap-command: interrupted before the daemon %s\n",
                   answered ? "finished" : "answered");
      return program::kExitIncomplete;
    }
    std::fprintf(stderr, answered ? "calibration not finished within %.0f s\n" : "no answer within %.0f s\n",
                 timeout_s);
    return program::kExitTimeout;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocap-command: %s\n", e.what());
    return program::kExitRuntime;
  }
}
