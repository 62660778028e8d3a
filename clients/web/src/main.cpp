// SPDX-License-Identifier: MIT
// mocap-web: a live 3D view of mocapd's skeleton in the browser. Subscribes to mocap/skeleton and
// mocap/status, serves the page (web_server.hpp) and streams both to it over a WebSocket, at most
// --max-rate frames per second of each actor; the page's calibrate and reset-heading buttons publish
// mocap/command, for the actor chosen on the page or every actor. Who
// may connect: access.hpp (Host allow-list, Origin, token); what a browser may send: web_server.hpp.
#include <arpa/inet.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "CommandPubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/text/names.hpp"
#include "mocap/wire/wire.hpp"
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

  /// The latest messages of each kind (a frame per actor), which a browser gets as soon as it connects.
  void remember(const std::string& type, std::string text) {
    const std::scoped_lock lock(mutex_);
    (type == "status" ? status_ : link_) = std::move(text);
  }
  void remember_frame(const std::string& actor, std::string text) {
    const std::scoped_lock lock(mutex_);
    frames_[actor] = std::move(text);
  }
  /// The daemon commands go to: the latest status's server, unless that name is not a valid one (no mocapd
  /// has it: its configuration is checked), which is then named in the refusal instead.
  void set_server(std::string_view server) {
    const std::scoped_lock lock(mutex_);
    server_problem_ = mocap::text::name_problem(server, mocap::text::kNameLength);
    server_ = server;
    shown_server_ = mocap::text::escaped(server, mocap::text::kNameLength);
  }
  [[nodiscard]] std::vector<std::string> welcome() const {
    const std::scoped_lock lock(mutex_);
    std::vector<std::string> out{hello_};
    for (const auto* text : {&status_, &link_}) {
      if (!text->empty()) out.push_back(*text);
    }
    for (const auto& [actor, text] : frames_) out.push_back(text);
    return out;
  }

  /// A browser's message: a command for the daemon. Returns the reply to that browser.
  std::string on_message(const std::string& text) {
    std::string error;
    const auto request = mocap::web::parse_command(text, error);
    if (!request) return mocap::web::command_error(error);
    mocap::Command command;
    std::string shown_server;
    {
      const std::scoped_lock lock(mutex_);
      if (server_problem_) {
        // command_error() escapes the reason: the name goes in as it came.
        return mocap::web::command_error("the daemon's name '" + server_ + "' is not a valid name (" +
                                         *server_problem_ + "): no command sent");
      }
      if (server_.empty())
        return mocap::web::command_error("no mocapd status received yet: no daemon to address");
      command.server(server_);
      command.id(next_id_++);
      shown_server = shown_server_;
    }
    fdds::PublicationMatchedStatus matched;
    command_writer_.get_publication_matched_status(matched);
    if (matched.current_count == 0) {
      return mocap::web::command_error(
          "no reader of mocap/command: mocapd has not matched mocap-web's command writer");
    }
    command.kind(request->kind);
    command.argument(request->argument);
    command.actor(request->actor);
    if (!command_writer_.write(&command)) return mocap::web::command_error("writing mocap/command failed");
    // Shown like every name from the network (parse_command() checked that it is one).
    const std::string shown_actor = mocap::text::escaped(request->actor, mocap::text::kNameLength);
    spdlog::info("command {} {}{} sent to {}, {}", command.id(), mocap::web::command_name(request->kind),
                 request->argument.empty() ? "" : " " + request->argument, shown_server,
                 shown_actor.empty() ? "every actor" : "actor " + shown_actor);
    return mocap::web::message_text({{"type", "command_sent"},
                                     {"id", command.id()},
                                     {"command", mocap::web::command_name(request->kind)},
                                     {"argument", request->argument},
                                     {"actor", shown_actor},
                                     {"server", shown_server}});
  }

 private:
  fdds::DataWriter& command_writer_;
  mutable std::mutex mutex_;
  std::string hello_;
  std::string status_, link_;
  std::map<std::string, std::string> frames_;  // actor → its latest frame message
  std::string server_;        // as on the wire, to address the daemon (if server_problem_ is nullopt)
  std::string shown_server_;  // escaped, to show
  std::optional<std::string> server_problem_;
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
      "Runs until SIGINT/SIGTERM/SIGHUP (exit 0); 1 also for a --bind that is not loopback without --token, "
      "2 for a bad --token file, 3 when it cannot listen (e.g. the port is in use) or its web server fails.");
  mocap::clients::DdsOptions dds_options;
  dds_options.add_to(app);
  int port = 8080;
  std::string bind = "127.0.0.1";
  double max_rate_hz = 30.0;
  std::string root = MOCAP_WEB_ROOT;
  std::string server_filter;
  std::vector<std::string> allowed_hosts;
  bool allow_no_origin = false;
  std::string token_file;
  std::size_t max_clients = 8;
  app.add_option("--port", port, "TCP port; 0: any free one (the printed URL says which)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", bind,
                 "address to listen on; one that is not loopback (e.g. 0.0.0.0) needs --token")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) { return is_ip_address(text) ? std::string{} : "not an IP address"; },
          "IP"));
  app.add_option("--allow-host", allowed_hosts,
                 "one more name the page may be reached by, as the browser's address bar has it: NAME "
                 "(with mocap-web's port) or NAME:PORT (a tunnel or proxy in front); repeatable. Always "
                 "allowed: the --bind address and localhost")
      ->check(CLI::Validator(
          [](const std::string& text) { return mocap::web::host_rule_problem(text).value_or(""); }, "HOST"));
  app.add_flag("--allow-no-origin", allow_no_origin,
               "accept WebSockets without an Origin header (scripts; every browser sends one)");
  app.add_option("--token", token_file,
                 "file holding the access token the page must offer to open its WebSocket (open the page "
                 "as http://HOST:PORT/#token=TOKEN); read once at start, one line of 32-256 characters "
                 "A-Z a-z 0-9 . _ ~ -, not readable by others. Required with a --bind that is not loopback");
  app.add_option("--max-clients", max_clients, "browsers connected at once; one more gets HTTP 503")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--max-rate", max_rate_hz,
                 "skeleton frames per second of each actor to the browsers, at most")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--root", root, "directory of the page (made by the build)")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  app.add_option("--server", server_filter,
                 "show and command only the mocapd of this name (its server.name; default: any)");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  if (!mocap::web::is_loopback_address(bind) && token_file.empty()) {
    std::fprintf(stderr,
                 "mocap-web: --bind %s is not a loopback address: whoever reaches it could command mocapd; "
                 "give --token FILE\n",
                 bind.c_str());
    return program::kExitUsage;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("mocap-web"));
  program::install_stop_signals();
  return mocap::clients::run_client("mocap-web", [&] {
    std::string token;
    try {
      if (!token_file.empty()) token = mocap::web::read_token_file(token_file);
    } catch (const mocap::web::TokenFileError& e) {
      // A refused token file is a configuration error like one in the DDS configuration.
      std::fprintf(stderr, "%s\n", e.what());
      return program::kExitConfig;
    }
    mocap::web::AccessRules access{
        .hosts = mocap::web::default_hosts(bind), .allow_no_origin = allow_no_origin, .token = token};
    access.hosts.insert(access.hosts.end(), allowed_hosts.begin(), allowed_hosts.end());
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
                     {"server_filter", mocap::text::escaped(server_filter)},
                     {"max_clients", max_clients},
                     {"messages_per_s", mocap::web::kMessagesPerSecond},
                     {"message_burst", mocap::web::kMessageBurst}};
    Bridge bridge(*command_writer, mocap::web::message_text(hello));
    std::unique_ptr<mocap::web::WebServer> web;
    try {
      web = std::make_unique<mocap::web::WebServer>(
          mocap::web::WebServerOptions{.bind = bind,
                                       .port = static_cast<std::uint16_t>(port),
                                       .root = root,
                                       .access = access,
                                       .max_clients = max_clients},
          mocap::web::WebServerHandlers{
              .on_message = [&bridge](const std::string& text) { return bridge.on_message(text); },
              .on_welcome = [&bridge] { return bridge.welcome(); },
              .refusal = [](std::string_view reason) { return mocap::web::command_error(reason); },
              .on_failure = [] { program::request_stop(); }});
    } catch (const mocap::web::ListenError& e) {
      std::fprintf(stderr, "mocap-web: %s\n", e.what());
      return program::kExitRuntime;
    }
    const std::string host = bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
    spdlog::info("domain {}, {} files from {}, at most {} frames/s to each browser, at most {} browsers",
                 config.domain, web->file_count(), root, max_rate_hz, max_clients);
    std::string hosts;
    for (const auto& h : web->access().hosts()) hosts += (hosts.empty() ? "" : " ") + h;
    spdlog::info("requests accepted with Host: {}", hosts);
    if (!mocap::web::is_loopback_address(bind)) {
      spdlog::warn(
          "listening on {}: whoever reaches it and has the token can see the skeleton and send commands",
          bind);
    }
    if (web->access().token_required()) {
      spdlog::info("the WebSocket needs the token of {}: open the page as http://{}:{}/#token=TOKEN",
                   token_file, host, web->port());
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
    // Each actor's newest frame not yet sent, so that --max-rate holds per actor and no actor's frames
    // crowd out another's. Bounded: a stray writer of made-up actors cannot grow it past ACTORS_LENGTH.
    std::map<std::string, mocap::SkeletonFrame> pending_frames;
    std::set<std::string> actors_shown;
    bool too_many_actors_logged = false;
    std::uint64_t frames_in = 0;
    std::uint64_t frames_out = 0;
    while (!program::stop_requested()) {
      auto now = Clock::now();
      auto wait = std::chrono::milliseconds(50);
      if (!pending_frames.empty()) {
        wait =
            std::min(wait, std::chrono::ceil<std::chrono::milliseconds>(std::max(next_frame_at - now, {})));
      }
      fdds::ConditionSeq active;
      waitset.wait(active,
                   eprosima::fastrtps::Duration_t(0, static_cast<std::uint32_t>(wait.count() * 1'000'000)));
      mocap::dds::take_available<mocap::SkeletonFrame>(
          *skeleton_reader, [&](const mocap::SkeletonFrame& frame, const auto& /*info*/) {
            ++frames_in;
            const std::string actor(mocap::server::view(frame.actor()));
            if (!actors_shown.contains(actor) && actors_shown.size() >= mocap::ACTORS_LENGTH) {
              if (!std::exchange(too_many_actors_logged, true)) {
                spdlog::warn(
                    "frames of more than {} actors: those of actor '{}' and any further one are not shown",
                    mocap::ACTORS_LENGTH, mocap::text::escaped(actor, mocap::text::kNameLength));
              }
              return;
            }
            actors_shown.insert(actor);
            pending_frames.insert_or_assign(actor, frame);
          });
      mocap::dds::take_available<mocap::ServerStatus>(
          *status_reader, [&](const mocap::ServerStatus& status, const auto& /*info*/) {
            if (!server_filter.empty() && mocap::server::view(status.server()) != server_filter) return;
            bridge.set_server(mocap::server::view(status.server()));
            auto text = mocap::web::message_text(mocap::web::status_json(status));
            bridge.remember("status", text);
            web->broadcast(std::move(text));
          });
      now = Clock::now();
      if (!pending_frames.empty() && now >= next_frame_at) {
        for (const auto& [actor, frame] : pending_frames) {
          auto text = mocap::web::message_text(mocap::web::frame_json(frame, frames_in));
          bridge.remember_frame(actor, text);
          web->broadcast(std::move(text));
          ++frames_out;
        }
        pending_frames.clear();
        // Keep the average at --max-rate even though frames arrive at the daemon's own pace.
        next_frame_at = std::max(next_frame_at + period, now - period);
      }
      if (now >= next_link_at) {
        next_link_at = now + std::chrono::seconds(1);
        fdds::PublicationMatchedStatus commands;
        command_writer->get_publication_matched_status(commands);
        const auto counters = web->counters();
        auto text = mocap::web::message_text({{"type", "link"},
                                              {"skeleton_writers", matched_writers(*skeleton_reader)},
                                              {"status_writers", matched_writers(*status_reader)},
                                              {"command_readers", commands.current_count},
                                              {"frames_in", frames_in},
                                              {"frames_out", frames_out},
                                              {"browsers", counters.browsers},
                                              {"dropped", counters.dropped},
                                              {"refused", counters.refused},
                                              {"bad_messages", counters.bad_messages},
                                              {"rate_limited", counters.rate_limited},
                                              {"handler_errors", counters.handler_errors}});
        bridge.remember("link", text);
        web->broadcast(std::move(text));
      }
    }
    web->stop();
    if (const auto failure = web->failure()) {
      spdlog::critical("stopping: the web server failed ({})", mocap::text::escaped(*failure));
      return program::kExitRuntime;
    }
    const auto counters = web->counters();
    spdlog::info(
        "stopping: {} frames received, {} sent to browsers; refused {} requests and {} messages ({} over "
        "the rate), {} handler errors",
        frames_in, frames_out, counters.refused, counters.bad_messages, counters.rate_limited,
        counters.handler_errors);
    return program::kExitOk;
  });
}
