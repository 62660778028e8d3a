// SPDX-License-Identifier: MIT
// The HTTP + WebSocket side of mocap-web, with Boost.Beast kept inside web_server.cpp (one translation
// unit: Beast costs ~13 s of compile time per unit). Serves the regular files found below a root directory
// at start and nothing else, and fans text messages out to every connected browser.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mocap::web {

/// The server cannot listen: a bad address, the port in use, no permission. what() says which.
class ListenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WebServerOptions {
  std::string bind = "127.0.0.1";  ///< IPv4 or IPv6 address to listen on
  std::uint16_t port = 8080;       ///< 0: any free port (WebServer::port() tells which)
  std::filesystem::path root;      ///< the page; must hold index.html
};

class WebServer {
 public:
  /// A text message from one browser; returns the reply to that browser (empty: none). Runs on the
  /// server's thread.
  using MessageHandler = std::function<std::string(const std::string& text)>;
  /// The messages a browser gets as soon as its WebSocket is open. Runs on the server's thread.
  using WelcomeHandler = std::function<std::vector<std::string>()>;

  /// Listens and starts serving on a thread of its own. Throws ListenError, or std::runtime_error when the
  /// root has no index.html.
  WebServer(const WebServerOptions& options, MessageHandler on_message, WelcomeHandler on_welcome);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  /// Number of files served (found below the root at start).
  [[nodiscard]] std::size_t file_count() const;
  /// Browsers connected over WebSocket now.
  [[nodiscard]] std::size_t client_count() const;
  /// Messages not sent because a browser's queue was full (it reads slower than we send).
  [[nodiscard]] std::uint64_t dropped_count() const;
  /// Sends `text` to every connected browser; thread-safe.
  void broadcast(std::string text);
  /// Closes every WebSocket (going away) and stops listening; idempotent, also done by the destructor.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap::web
