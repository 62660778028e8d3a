// SPDX-License-Identifier: MIT
// The HTTP + WebSocket side of mocap-web, with Boost.Beast kept inside web_server.cpp (one translation
// unit: Beast costs ~13 s of compile time per unit). Serves the regular files found below a root directory
// at start and nothing else, to requests whose Host is allowed (access.hpp), opens WebSockets at /ws for
// the page's own origin (and its token), at most max_clients at once, and fans text messages out to every
// connected browser. Nothing a peer sends ends the server: every failure is answered, counted and logged.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "access.hpp"

namespace mocap::web {

/// The server cannot listen: a bad address, the port in use, no permission. what() says which.
class ListenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Per browser: messages it may send, at most kMessageBurst at once and kMessagesPerSecond on average.
inline constexpr double kMessagesPerSecond = 10;
inline constexpr int kMessageBurst = 20;
/// The largest message a browser may send (the page's commands are below 100 bytes).
inline constexpr std::size_t kMaxBrowserMessage = 4096;
/// HTTP connections (not upgraded) at once. At the bound a new one takes the place of the one that has
/// waited longest for a request head (a slowloris, or an idle keep-alive); when every connection is busy
/// with a request, the new one is closed at once.
inline constexpr std::size_t kMaxHttpConnections = 64;
/// HTTP connections at once from one address: one client cannot hold every slot.
inline constexpr std::size_t kMaxHttpConnectionsPerClient = 16;

struct WebServerOptions {
  std::string bind = "127.0.0.1";  ///< IPv4 or IPv6 address to listen on
  std::uint16_t port = 8080;       ///< 0: any free port (WebServer::port() tells which)
  std::filesystem::path root;      ///< the page; must hold index.html
  AccessRules access;              ///< allowed hosts, Origin rule, token
  std::size_t max_clients = 8;     ///< WebSockets at once; one more gets 503
};

struct WebServerHandlers {
  /// A text message from one browser; returns the reply to that browser (empty: none). A
  /// std::exception from it is caught: counted, logged and answered with `refusal`.
  std::function<std::string(const std::string& text)> on_message;
  /// The messages a browser gets as soon as its WebSocket is open.
  std::function<std::vector<std::string>()> on_welcome;
  /// The reply to a browser message that was refused (binary, too many, its handler failed): `reason`.
  std::function<std::string(std::string_view reason)> refusal;
  /// Called on the server's thread if it ends by an exception that is not a std::exception from a handler
  /// (a bug): the server serves no more; failure() says why. E.g. to ask the program to stop.
  std::function<void()> on_failure;
};

/// What the server refused and caught so far (counted since start).
struct WebServerCounters {
  std::size_t browsers = 0;          ///< WebSockets open now
  std::uint64_t dropped = 0;         ///< messages not sent: a browser's queue was full
  std::uint64_t refused = 0;         ///< requests refused for their Host, Origin, token or the caps
  std::uint64_t bad_messages = 0;    ///< browser messages refused: binary, rate-limited, handler failed
  std::uint64_t rate_limited = 0;    ///< of those, over the per-browser rate
  std::uint64_t handler_errors = 0;  ///< exceptions caught from the message and welcome handlers
};

class WebServer {
 public:
  /// Listens and starts serving on a thread of its own. Throws ListenError, or std::runtime_error when the
  /// root has no index.html.
  WebServer(const WebServerOptions& options, WebServerHandlers handlers);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  /// Number of files served (found below the root at start).
  [[nodiscard]] std::size_t file_count() const;
  /// The Host header values accepted.
  [[nodiscard]] const AccessPolicy& access() const;
  [[nodiscard]] WebServerCounters counters() const;
  /// Why the server's thread ended by an exception (WebServerHandlers::on_failure), or nullopt.
  [[nodiscard]] std::optional<std::string> failure() const;
  /// Sends `text` to every connected browser; thread-safe.
  void broadcast(std::string text);
  /// Closes every WebSocket (going away) and stops listening; idempotent, also done by the destructor.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap::web
