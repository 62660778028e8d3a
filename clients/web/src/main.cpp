// SPDX-License-Identifier: MIT
// mocap-web: a live 3D view of mocapd's skeleton in the browser. Subscribes to mocap/skeleton and
// mocap/status, serves the page (web_server.hpp) and streams both to it over a WebSocket, at most
// --max-rate frames per second; the page's calibrate and reset-heading buttons publish mocap/command.
#include <arpa/inet.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "CommandPubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "web_server.hpp"
#include "wire_json.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace program = mocap::program;

bool is_ip_address(const std::string& text) {
  unsigned char buffer[16];
  return inet_pton(AF_INET, text.c_str(), buffer) == 1 || inet_pton(AF_INET6, text.c_str(), buffer) == 1;
}

/// What the browsers' side (the server's thread) and the DDS loop (main thread) share.
class Bridge {
 public:
  Bridge(fdds::DataWriter& command_writer, std::string hello)
      : command_writer_(command_writer),
        hello_(std::move(hello)),
        next_id_(std::random_device{}() & 0xffffff) {}

  /// The latest messages of each kind, which a browser gets as soon as it connects.
  void remember(const std::string& type, std::string text) {
    const std::scoped_lock lock(mutex_);
    (type == "frame" ? frame_ : type == "status" ? status_ : link_) = std::move(text);
  }
  void set_server(const std::string& server) {
    const std::scoped_lock lock(mutex_);
    server_ = server;
  }
  [[nodiscard]] std::vector<std::string> welcome() const {
    const std::scoped_lock lock(mutex_);
    std::vector<std::string> out{hello_};
    for (const auto* text : {&status_, &link_, &frame_}) {
      if (!text->empty()) out.push_back(*text);
    }
    return out;
  }

  /// A browser's message: a command for the daemon. Returns the reply to that browser.
  std::string on_message(const std::string& text) {
    std::string error;
    const auto request = mocap::web::parse_command(text, error);
    if (!request) return json{{"type", "command_error"}, {"message", error}}.dump();
    mocap::Command command;
    {
      const std::scoped_lock lock(mutex_);
      if (server_.empty()) {
        return json{{"type", "command_error"},
                    {"message", "no mocapd status received yet: no daemon to address"}}
            .dump();
      }
      command.server(server_);
      command.id(next_id_++);
    }
    fdds::PublicationMatchedStatus matched;
    command_writer_.get_publication_matched_status(matched);
    if (matched.current_count == 0) {
      return json{
          {"type", "command_error"},
          {"message", "no reader of mocap/command: mocapd has not matched mocap-web's command writer"}}
          .dump();
    }
    command.kind(request->kind);
    command.argument(request->argument);
    if (!command_writer_.write(&command)) {
      return json{{"type", "command_error"}, {"message", "writing mocap/command failed"}}.dump();
    }
    spdlog::info("command {} {}{} sent to {}", command.id(), mocap::web::command_name(request->kind),
                 request->argument.empty() ? "" : " " + request->argument, command.server());
    return json{{"type", "command_sent"},
                {"id", command.id()},
                {"command", mocap::web::command_name(request->kind)},
                {"argument", request->argument},
                {"server", command.server()}}
        .dump();
  }

 private:
  fdds::DataWriter& command_writer_;
  mutable std::mutex mutex_;
  std::string hello_;
  std::string frame_, status_, link_;
  std::string server_;
  std::uint32_t next_id_;
};

int matched_writers(fdds::DataReader& reader) {
  fdds::SubscriptionMatchedStatus status;
  reader.get_subscription_matched_status(status);
  return status.current_count;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-web: a live 3D view of mocapd's skeleton in the browser. Subscribes to mocap/skeleton and "
      "mocap/status, serves the page over HTTP and streams both over a WebSocket (/ws); the page's "
      "calibrate and reset-heading buttons publish mocap/command. Prints the page's URL at start."};
  program::add_conventions(
      app, "mocap-web",
      "Runs until SIGINT/SIGTERM/SIGHUP (exit 0); 3 also when it cannot listen (e.g. the "
      "port is in use).");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  int port = 8080;
  std::string bind = "127.0.0.1";
  double max_rate_hz = 30.0;
  std::string root = MOCAP_WEB_ROOT;
  std::string server_filter;
  app.add_option("--port", port, "TCP port; 0: any free one (the printed URL says which)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", bind,
                 "address to listen on; 0.0.0.0 or :: opens the viewer, and its commands, to the network")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) { return is_ip_address(text) ? std::string{} : "not an IP address"; },
          "IP"));
  app.add_option("--max-rate", max_rate_hz, "skeleton frames per second to the browsers, at most")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--root", root, "directory of the page (made by the build)")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  app.add_option("--server", server_filter,
                 "show and command only the mocapd of this name (its server.name; default: any)");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;

  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-web"));
  program::install_stop_signals();
  return mocap::clients::run_client("mocap-web", [&] {
    const auto config = dds_options.load();
    mocap::dds::Participant participant(config.domain, config.transport, "mocap-web");
    auto* skeleton_reader = participant.make_reader<mocap::SkeletonFramePubSubType>(
        mocap::dds::kSkeletonTopic, config.topics.skeleton);
    auto* status_reader = participant.make_reader<mocap::ServerStatusPubSubType>(mocap::dds::kStatusTopic,
                                                                                 config.topics.status);
    auto* command_writer =
        participant.make_writer<mocap::CommandPubSubType>(mocap::dds::kCommandTopic, config.topics.command);

    const json hello{{"type", "hello"},
                     {"program", "mocap-web"},
                     {"domain", config.domain},
                     {"max_rate_hz", max_rate_hz},
                     {"server_filter", server_filter}};
    Bridge bridge(*command_writer, hello.dump());
    std::unique_ptr<mocap::web::WebServer> web;
    try {
      web = std::make_unique<mocap::web::WebServer>(
          mocap::web::WebServerOptions{.bind = bind, .port = static_cast<std::uint16_t>(port), .root = root},
          [&bridge](const std::string& text) { return bridge.on_message(text); },
          [&bridge] { return bridge.welcome(); });
    } catch (const mocap::web::ListenError& e) {
      std::fprintf(stderr, "mocap-web: %s\n", e.what());
      return program::kExitRuntime;
    }
    const std::string host = bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
    spdlog::info("domain {}, {} files from {}, at most {} frames/s to each browser", config.domain,
                 web->file_count(), root, max_rate_hz);
    if (bind != "127.0.0.1" && bind != "::1") {
      spdlog::warn("listening on {}: whoever reaches it can see the skeleton and send commands", bind);
    }
    std::printf("mocap-web: http://%s:%u/\n", host.c_str(), static_cast<unsigned>(web->port()));
    std::fflush(stdout);

    fdds::WaitSet waitset;
    for (auto* reader : {skeleton_reader, status_reader}) {
      reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      waitset.attach_condition(reader->get_statuscondition());
    }
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / max_rate_hz));
    auto next_frame_at = Clock::now();
    auto next_link_at = Clock::now();
    mocap::SkeletonFrame latest;
    bool frame_pending = false;
    std::uint64_t frames_in = 0;
    std::uint64_t frames_out = 0;
    while (!program::stop_requested()) {
      auto now = Clock::now();
      auto wait = std::chrono::milliseconds(50);
      if (frame_pending) {
        wait =
            std::min(wait, std::chrono::ceil<std::chrono::milliseconds>(std::max(next_frame_at - now, {})));
      }
      fdds::ConditionSeq active;
      waitset.wait(active,
                   eprosima::fastrtps::Duration_t(0, static_cast<std::uint32_t>(wait.count() * 1'000'000)));
      mocap::dds::take_available<mocap::SkeletonFrame>(
          *skeleton_reader, [&](const mocap::SkeletonFrame& frame, const auto& /*info*/) {
            latest = frame;
            frame_pending = true;
            ++frames_in;
          });
      mocap::dds::take_available<mocap::ServerStatus>(
          *status_reader, [&](const mocap::ServerStatus& status, const auto& /*info*/) {
            if (!server_filter.empty() && status.server() != server_filter) return;
            bridge.set_server(status.server().to_string());
            auto text = mocap::web::status_json(status).dump();
            bridge.remember("status", text);
            web->broadcast(std::move(text));
          });
      now = Clock::now();
      if (frame_pending && now >= next_frame_at) {
        auto text = mocap::web::frame_json(latest, frames_in).dump();
        bridge.remember("frame", text);
        web->broadcast(std::move(text));
        frame_pending = false;
        ++frames_out;
        // Keep the average at --max-rate even though frames arrive at the daemon's own pace.
        next_frame_at = std::max(next_frame_at + period, now - period);
      }
      if (now >= next_link_at) {
        next_link_at = now + std::chrono::seconds(1);
        fdds::PublicationMatchedStatus commands;
        command_writer->get_publication_matched_status(commands);
        auto text = json{{"type", "link"},
                         {"skeleton_writers", matched_writers(*skeleton_reader)},
                         {"status_writers", matched_writers(*status_reader)},
                         {"command_readers", commands.current_count},
                         {"frames_in", frames_in},
                         {"frames_out", frames_out},
                         {"browsers", web->client_count()},
                         {"dropped", web->dropped_count()}}
                        .dump();
        bridge.remember("link", text);
        web->broadcast(std::move(text));
      }
    }
    spdlog::info("stopping: {} frames received, {} sent to browsers", frames_in, frames_out);
    web->stop();
    return program::kExitOk;
  });
}
