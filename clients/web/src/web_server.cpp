// SPDX-License-Identifier: MIT
// Boost.Beast lives here and nowhere else. One I/O thread runs every socket, so the session set, the
// connection counts and the per-browser queues need no locks; broadcast() posts onto that thread. Every
// peer is hostile until its request passed AccessPolicy; every failure it causes ends its own connection
// at most, never the thread.
#include "web_server.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <fstream>
#include <list>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include "mocap/text/names.hpp"
#include "token_bucket.hpp"

namespace mocap::web {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using mocap::text::escaped;

constexpr std::size_t kMaxQueuedMessages = 64;  // per browser; beyond this new messages are dropped
constexpr std::size_t kMaxRequestHeader = 8 * 1024;
constexpr std::size_t kMaxRequestBody = 8 * 1024;
// A request's head must arrive within this from the moment the connection waits for it (an idle keep-alive
// connection ends after it), and its body within kRequestTimeout from then: a client that trickles bytes
// holds a connection for no longer.
constexpr auto kRequestHeadTimeout = std::chrono::seconds(5);
constexpr auto kRequestTimeout = std::chrono::seconds(15);
// A WebSocket that sends nothing for this long gets a ping at half of it; without an answer it is closed.
constexpr auto kWebSocketIdleTimeout = std::chrono::seconds(30);
constexpr auto kLinger = std::chrono::seconds(2);              // reading what a closed connection still sends
constexpr auto kAcceptRetry = std::chrono::milliseconds(100);  // after accept fails (e.g. out of descriptors)
constexpr const char* kServerName = "mocap-web";
// The page runs only its own scripts and talks only to its own origin; no other site may frame it (a
// framed page could be clicked on unseen).
constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; "
    "frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

struct ServedFile {
  std::filesystem::path path;
  std::string type;
};
/// URL path ("/index.html") → file. Only these are ever served: a request is looked up as it is, so no
/// "..", encoded or not, can reach anything else.
using FileMap = std::map<std::string, ServedFile, std::less<>>;

std::string mime_type(const std::filesystem::path& path) {
  static const std::map<std::string, std::string> kTypes = {{".html", "text/html; charset=utf-8"},
                                                            {".js", "text/javascript; charset=utf-8"},
                                                            {".css", "text/css; charset=utf-8"},
                                                            {".json", "application/json"},
                                                            {".png", "image/png"},
                                                            {".svg", "image/svg+xml"},
                                                            {".txt", "text/plain; charset=utf-8"},
                                                            {".ico", "image/x-icon"}};
  const auto it = kTypes.find(path.extension().string());
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

FileMap scan(const std::filesystem::path& root) {
  FileMap files;
  std::error_code ec;
  for (std::filesystem::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const auto relative = std::filesystem::relative(it->path(), root).generic_string();
    files.emplace("/" + relative, ServedFile{it->path(), mime_type(it->path())});
  }
  if (ec) throw std::runtime_error("cannot read the page directory " + root.string() + ": " + ec.message());
  if (!files.contains("/index.html")) throw std::runtime_error("no index.html in " + root.string());
  return files;
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return std::move(out).str();
}

std::string_view view(beast::string_view text) { return {text.data(), text.size()}; }

/// The path of a request target: without query or fragment, "/" meaning "/index.html".
std::string_view target_path(beast::string_view full) {
  auto target = view(full);
  target = target.substr(0, target.find_first_of("?#"));
  return target == "/" ? std::string_view("/index.html") : target;
}

std::string peer_of(const tcp::socket& socket) {
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "a peer";
  std::ostringstream out;
  out << endpoint;
  return out.str();
}

class WsSession;
class HttpSession;

/// What the sessions share; touched only on the I/O thread (the counters are read elsewhere).
struct Shared {
  Shared(FileMap files_, WebServerHandlers handlers_, std::size_t max_clients_)
      : files(std::move(files_)), handlers(std::move(handlers_)), max_clients(max_clients_) {}

  FileMap files;
  WebServerHandlers handlers;
  std::optional<AccessPolicy> access;  // set once the port is known
  std::size_t max_clients;
  std::set<std::shared_ptr<WsSession>> sessions;  // open WebSockets
  std::size_t websocket_slots = 0;                // open and opening WebSockets: what max_clients bounds
  std::size_t http_connections = 0;
  std::map<net::ip::address, std::size_t> connections_of;  // HTTP connections by peer address
  std::list<std::weak_ptr<HttpSession>> awaiting_head;     // waiting for a request head, longest first
  TokenBucket log_budget{1.0, 20};  // lines about refusals: a flood of them must not flood the log
  std::uint64_t unlogged = 0;

  std::atomic<std::size_t> browsers{0};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> refused{0};
  std::atomic<std::uint64_t> bad_messages{0};
  std::atomic<std::uint64_t> rate_limited{0};
  std::atomic<std::uint64_t> handler_errors{0};

  /// Logs `what` (already escaped) unless the log budget is spent; says how many lines it left out.
  void log(spdlog::level::level_enum level, const std::string& what) {
    if (!log_budget.take()) {
      ++unlogged;
      return;
    }
    if (unlogged > 0) {
      spdlog::log(level, "{} ({} similar lines left out)", what, unlogged);
      unlogged = 0;
    } else {
      spdlog::log(level, "{}", what);
    }
  }

  /// The reply to a refused browser message, or nothing if even that fails.
  std::string refusal(std::string_view reason) {
    try {
      return handlers.refusal(reason);
    } catch (const std::exception& e) {
      ++handler_errors;
      log(spdlog::level::err, "cannot make the reply to a refused message: " + escaped(e.what()));
      return {};
    }
  }
};

/// One browser's WebSocket: a read loop for its commands and a queue of messages to write, one at a time.
/// Holds one of the max_clients slots from its creation to forget().
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Shared& shared, std::string peer, bool select_subprotocol)
      : ws_(std::move(socket)),
        shared_(shared),
        peer_(std::move(peer)),
        select_subprotocol_(select_subprotocol) {
    ++shared_.websocket_slots;
  }
  ~WsSession() { release_slot(); }
  WsSession(const WsSession&) = delete;
  WsSession& operator=(const WsSession&) = delete;

  void run(http::request<http::string_body> request) {
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = kWebSocketIdleTimeout;
    timeouts.keep_alive_pings = true;
    ws_.set_option(timeouts);
    ws_.set_option(
        websocket::stream_base::decorator([select = select_subprotocol_](websocket::response_type& response) {
          response.set(http::field::server, kServerName);
          if (select) response.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
        }));
    ws_.read_message_max(kMaxBrowserMessage);
    ws_.async_accept(request, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  void send(const std::shared_ptr<const std::string>& text) {
    if (closing_ || !open_) return;
    if (queue_.size() >= kMaxQueuedMessages) {
      ++shared_.dropped;
      return;
    }
    queue_.push_back(text);
    if (queue_.size() == 1) write_next();
  }

  /// Closes with "going away" once what is being written is out.
  void close() {
    if (closing_) return;
    closing_ = true;
    if (queue_.empty()) do_close();
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) {
      release_slot();
      return;
    }
    open_ = true;
    shared_.sessions.insert(shared_from_this());
    ++shared_.browsers;
    ws_.text(true);
    try {
      for (auto& message : shared_.handlers.on_welcome()) {
        send(std::make_shared<const std::string>(std::move(message)));
      }
    } catch (const std::exception& e) {
      ++shared_.handler_errors;
      shared_.log(spdlog::level::err, "cannot welcome " + peer_ + ": " + escaped(e.what()));
    }
    read();
  }

  void read() { ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this())); }

  void on_read(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) {
      // Beast has already answered what it refuses itself: text that is not UTF-8 (close 1007), a message
      // above kMaxBrowserMessage (1009), a protocol violation (1002).
      if (ec != websocket::error::closed && ec != net::error::operation_aborted) {
        shared_.log(spdlog::level::info, "WebSocket of " + peer_ + " ended: " + ec.message());
      }
      forget();
      return;
    }
    if (!budget_.take()) {
      ++shared_.bad_messages;
      ++shared_.rate_limited;
      // One reply per run of refused messages, so that a flood does not fill the queue with replies.
      if (!limited_) {
        limited_ = true;
        reply(shared_.refusal("too many messages: at most " + std::to_string(kMessageBurst) +
                              " at once and " + std::to_string(static_cast<int>(kMessagesPerSecond)) +
                              " a second; this one and the next ones are dropped"));
      }
    } else {
      limited_ = false;
      if (!ws_.got_text()) {
        ++shared_.bad_messages;
        reply(shared_.refusal("binary messages are not accepted: JSON text only"));
      } else {
        reply(handle(beast::buffers_to_string(buffer_.data())));
      }
    }
    buffer_.consume(buffer_.size());
    read();
  }

  std::string handle(const std::string& text) {
    try {
      return shared_.handlers.on_message(text);
    } catch (const std::exception& e) {
      ++shared_.handler_errors;
      ++shared_.bad_messages;
      shared_.log(spdlog::level::err, "a message of " + peer_ + " failed: " + escaped(e.what()));
      return shared_.refusal("mocap-web could not handle this message: " + escaped(e.what()));
    }
  }

  void reply(std::string text) {
    if (!text.empty()) send(std::make_shared<const std::string>(std::move(text)));
  }

  void write_next() {
    ws_.async_write(net::buffer(*queue_.front()),
                    beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) {
      forget();
      return;
    }
    queue_.pop_front();
    if (!queue_.empty()) {
      write_next();
    } else if (closing_) {
      do_close();
    }
  }

  void do_close() {
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
    forget();
  }

  void forget() {
    if (shared_.sessions.erase(shared_from_this()) > 0) --shared_.browsers;
    open_ = false;
    queue_.clear();
    release_slot();
  }

  void release_slot() {
    if (!holds_slot_) return;
    holds_slot_ = false;
    --shared_.websocket_slots;
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  Shared& shared_;
  std::string peer_;
  bool select_subprotocol_;
  TokenBucket budget_{kMessagesPerSecond, kMessageBurst};
  bool limited_ = false;
  bool open_ = false;
  bool closing_ = false;
  bool holds_slot_ = true;
};

using Response = http::response<http::string_body>;

void set_common_headers(Response& response) {
  response.set(http::field::server, kServerName);
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.set("Referrer-Policy", "no-referrer");
  response.set("X-Frame-Options", "DENY");
  response.set("Content-Security-Policy", kContentSecurityPolicy);
  response.set("Cross-Origin-Resource-Policy", "same-origin");
  response.set("Cross-Origin-Opener-Policy", "same-origin");
}

Response text_response(unsigned version, bool keep_alive, http::status status, std::string text) {
  Response response{status, version};
  set_common_headers(response);
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(keep_alive);
  response.body() = std::move(text) + "\n";
  response.prepare_payload();
  return response;
}

Response text_response(const http::request<http::string_body>& request, http::status status,
                       std::string text) {
  return text_response(request.version(), request.keep_alive(), status, std::move(text));
}

/// GET/HEAD of one of the served files; every other request gets an error.
Response file_response(const http::request<http::string_body>& request, const FileMap& files) {
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    auto response = text_response(request, http::status::method_not_allowed, "only GET and HEAD");
    response.set(http::field::allow, "GET, HEAD");
    return response;
  }
  const auto it = files.find(target_path(request.target()));
  if (it == files.end()) return text_response(request, http::status::not_found, "not found");
  auto body = read_file(it->second.path);
  if (!body) return text_response(request, http::status::internal_server_error, "cannot read the file");
  Response response{http::status::ok, request.version()};
  set_common_headers(response);
  response.set(http::field::content_type, it->second.type);
  response.keep_alive(request.keep_alive());
  if (request.method() == http::verb::head) {
    response.content_length(body->size());
  } else {
    response.body() = std::move(*body);
    response.prepare_payload();
  }
  return response;
}

/// One HTTP connection: requests in turn (keep-alive), until it upgrades to a WebSocket at /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, net::ip::address address, Shared& shared)
      : peer_(peer_of(socket)), address_(address), stream_(std::move(socket)), shared_(shared) {
    ++shared_.http_connections;
    ++shared_.connections_of[address_];
  }
  ~HttpSession() {
    stop_awaiting_head();
    --shared_.http_connections;
    if (--shared_.connections_of[address_] == 0) shared_.connections_of.erase(address_);
  }
  HttpSession(const HttpSession&) = delete;
  HttpSession& operator=(const HttpSession&) = delete;

  void read() {
    parser_.emplace();
    parser_->header_limit(kMaxRequestHeader);
    parser_->body_limit(kMaxRequestBody);
    stream_.expires_after(kRequestHeadTimeout);
    awaiting_head_ = shared_.awaiting_head.insert(shared_.awaiting_head.end(), weak_from_this());
    http::async_read_header(stream_, buffer_, *parser_,
                            beast::bind_front_handler(&HttpSession::on_head, shared_from_this()));
  }

  /// Closes the connection to make room for a new one (Listener): it was waiting for a request head.
  void evict() {
    stop_awaiting_head();
    shared_.log(spdlog::level::warn, "closed a connection from " + peer_ +
                                         " that sent no request head, to make room for a new one");
    beast::error_code ec;
    stream_.socket().close(ec);
  }

 private:
  void stop_awaiting_head() {
    if (!awaiting_head_) return;
    shared_.awaiting_head.erase(*awaiting_head_);
    awaiting_head_.reset();
  }

  void on_head(beast::error_code ec, std::size_t bytes) {
    stop_awaiting_head();
    if (ec) return on_read(ec, bytes);
    stream_.expires_after(kRequestTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec == http::error::header_limit) {
      refuse_unread(http::status::request_header_fields_too_large, "request header above 8 KiB");
    } else if (ec == http::error::body_limit) {
      refuse_unread(http::status::payload_too_large, "request body above 8 KiB");
    } else if (ec && std::string_view(ec.category().name()) == "beast.http" &&
               ec != http::error::end_of_stream && ec != http::error::partial_message) {
      refuse_unread(http::status::bad_request, "not an HTTP/1 request: " + ec.message());
    } else if (ec) {
      shutdown();  // the peer went away or timed out
    } else {
      on_request(parser_->release());
    }
  }

  void on_request(http::request<http::string_body> request) {
    // Beast's request[] reads the first of repeated fields; a proxy or cache before mocap-web may read the
    // last, so a request that names two hosts (or origins) is answered by neither.
    for (const auto field : {http::field::host, http::field::origin}) {
      if (request.count(field) > 1) {
        const std::string name(http::to_string(field));
        return refuse(request, http::status::bad_request, "two " + name + " headers", name);
      }
    }
    if (const auto problem = shared_.access->host_problem(view(request[http::field::host]))) {
      return refuse(request, http::status::misdirected_request, *problem,
                    "Host '" + escaped(view(request[http::field::host]), 128) + "'");
    }
    if (!websocket::is_upgrade(request)) return respond(file_response(request, shared_.files));
    if (target_path(request.target()) != "/ws") {
      return respond(text_response(request, http::status::not_found, "WebSocket only at /ws"));
    }
    const auto origin = view(request[http::field::origin]);
    if (const auto problem = shared_.access->origin_problem(origin, view(request[http::field::host]))) {
      return refuse(request, http::status::forbidden, *problem, "Origin '" + escaped(origin, 128) + "'");
    }
    const auto protocols = view(request[http::field::sec_websocket_protocol]);
    if (const auto problem = shared_.access->token_problem(protocols)) {
      return refuse(request, http::status::forbidden, *problem, "WebSocket");
    }
    if (shared_.websocket_slots >= shared_.max_clients) {
      return refuse(request, http::status::service_unavailable,
                    "too many browsers: mocap-web --max-clients " + std::to_string(shared_.max_clients) +
                        " are connected",
                    "WebSocket");
    }
    bool select = false;
    for (const auto protocol : subprotocols(protocols)) select = select || protocol == kSubprotocol;
    stream_.expires_never();
    std::make_shared<WsSession>(stream_.release_socket(), shared_, peer_, select)->run(std::move(request));
  }

  /// Refuses a request with `status` and `reason` (the body), logs it with `what` (escaped) and closes.
  void refuse(const http::request<http::string_body>& request, http::status status, const std::string& reason,
              const std::string& what) {
    ++shared_.refused;
    shared_.log(spdlog::level::warn, "refused " + what + " from " + peer_ + ": " + reason);
    auto response = text_response(request.version(), false, status, reason);
    if (status == http::status::service_unavailable) response.set(http::field::retry_after, "5");
    respond(std::move(response));
  }

  /// The same for a request that could not be read whole: answered, then closed.
  void refuse_unread(http::status status, const std::string& reason) {
    ++shared_.refused;
    shared_.log(spdlog::level::warn, "refused a request from " + peer_ + ": " + reason);
    respond(text_response(11, false, status, reason));
  }

  void respond(Response&& response) {
    auto held = std::make_shared<Response>(std::move(response));
    http::async_write(stream_, *held, [self = shared_from_this(), held](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (held->need_eof()) return self->shutdown();
      self->read();
    });
  }

  /// Ends the connection: no more from us, and what the peer still sends is read and dropped until it
  /// closes too (for at most kLinger). Closing with unread data would reset the connection, and the peer
  /// could lose the response it was sent.
  void shutdown() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.expires_after(kLinger);
    drain();
  }

  void drain() {
    stream_.async_read_some(net::buffer(drained_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (!ec) self->drain();
                            });
  }

  std::string peer_;
  net::ip::address address_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<std::list<std::weak_ptr<HttpSession>>::iterator> awaiting_head_;
  std::array<char, 512> drained_{};
  Shared& shared_;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint, Shared& shared)
      : ioc_(ioc), acceptor_(ioc), retry_(ioc), shared_(shared) {
    const auto where = [&] {
      std::ostringstream out;
      out << endpoint;
      return out.str();
    };
    beast::error_code ec;
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw ListenError("cannot listen on " + where() + ": " + ec.message());
  }

  [[nodiscard]] std::uint16_t port() const { return acceptor_.local_endpoint().port(); }

  void accept() {
    acceptor_.async_accept(ioc_, beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
  }

  void close() {
    beast::error_code ec;
    acceptor_.close(ec);
    retry_.cancel();
  }

 private:
  void on_accept(beast::error_code ec, tcp::socket socket) {
    if (!acceptor_.is_open()) return;
    if (ec) {
      // E.g. out of file descriptors: try again a little later rather than spin on the error.
      shared_.log(spdlog::level::err, "cannot accept a connection: " + ec.message());
      retry_.expires_after(kAcceptRetry);
      retry_.async_wait([self = shared_from_this()](beast::error_code wait_ec) {
        if (!wait_ec) self->accept();
      });
      return;
    }
    beast::error_code peer_ec;
    const auto address = socket.remote_endpoint(peer_ec).address();
    const auto refuse = [&](const std::string& why) {
      ++shared_.refused;
      shared_.log(spdlog::level::warn, "refused a connection from " + peer_of(socket) + ": " + why);
      beast::error_code close_ec;
      socket.close(close_ec);
    };
    if (peer_ec) {
      refuse("it is gone");
    } else if (const auto it = shared_.connections_of.find(address);
               it != shared_.connections_of.end() && it->second >= kMaxHttpConnectionsPerClient) {
      refuse("already " + std::to_string(kMaxHttpConnectionsPerClient) + " HTTP connections from there");
    } else if (shared_.http_connections >= kMaxHttpConnections && !make_room()) {
      refuse("already " + std::to_string(kMaxHttpConnections) +
             " HTTP connections, each busy with a request");
    } else {
      std::make_shared<HttpSession>(std::move(socket), address, shared_)->read();
    }
    accept();
  }

  /// Evicts the connection that has waited longest for a request head; false if none is waiting.
  bool make_room() {
    while (!shared_.awaiting_head.empty()) {
      const auto oldest = shared_.awaiting_head.front().lock();
      if (oldest) {
        oldest->evict();
        return true;
      }
      shared_.awaiting_head.pop_front();  // ended meanwhile
    }
    return false;
  }

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer retry_;
  Shared& shared_;
};

}  // namespace

struct WebServer::Impl {
  Impl(FileMap files, WebServerHandlers handlers, std::size_t max_clients)
      : shared(std::move(files), std::move(handlers), max_clients) {}

  // Declared before the io_context, destroyed after it: the handlers still queued in it hold sessions that
  // count themselves out of `shared` when they go. The sessions in shared.sessions go in stop(), while the
  // io_context their sockets need still exists.
  Shared shared;
  net::io_context ioc{1};
  std::shared_ptr<Listener> listener;
  std::thread thread;
  bool stopped = false;
  mutable std::mutex failure_mutex;
  std::optional<std::string> failure;

  void fail(const std::string& why) {
    spdlog::critical("the web server's thread ended: {}", escaped(why));
    {
      const std::scoped_lock lock(failure_mutex);
      failure = why;
    }
    try {
      if (shared.handlers.on_failure) shared.handlers.on_failure();
    } catch (const std::exception& e) {
      spdlog::critical("and telling so failed: {}", escaped(e.what()));
    }
  }
};

WebServer::WebServer(const WebServerOptions& options, WebServerHandlers handlers) {
  beast::error_code ec;
  const auto address = net::ip::make_address(options.bind, ec);
  if (ec) throw ListenError("'" + options.bind + "' is not an IPv4 or IPv6 address");
  impl_ = std::make_unique<Impl>(scan(options.root), std::move(handlers), options.max_clients);
  impl_->listener =
      std::make_shared<Listener>(impl_->ioc, tcp::endpoint(address, options.port), impl_->shared);
  impl_->shared.access.emplace(options.access, impl_->listener->port());
  impl_->listener->accept();
  impl_->thread = std::thread([impl = impl_.get()] {
    // Every handler catches what its peer can cause; what still arrives here is a bug or out of memory.
    try {
      impl->ioc.run();
    } catch (const std::exception& e) {
      impl->fail(e.what());
    } catch (...) {
      impl->fail("an exception that is not a std::exception");
    }
  });
}

WebServer::~WebServer() { stop(); }

std::uint16_t WebServer::port() const { return impl_->listener->port(); }
std::size_t WebServer::file_count() const { return impl_->shared.files.size(); }
const AccessPolicy& WebServer::access() const { return *impl_->shared.access; }

WebServerCounters WebServer::counters() const {
  const auto& s = impl_->shared;
  return {.browsers = s.browsers.load(),
          .dropped = s.dropped.load(),
          .refused = s.refused.load(),
          .bad_messages = s.bad_messages.load(),
          .rate_limited = s.rate_limited.load(),
          .handler_errors = s.handler_errors.load()};
}

std::optional<std::string> WebServer::failure() const {
  const std::scoped_lock lock(impl_->failure_mutex);
  return impl_->failure;
}

void WebServer::broadcast(std::string text) {
  auto message = std::make_shared<const std::string>(std::move(text));
  net::post(impl_->ioc, [impl = impl_.get(), message] {
    for (const auto& session : impl->shared.sessions) session->send(message);
  });
}

void WebServer::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  // Close every WebSocket cleanly, give the close frames a moment to leave, then stop whatever is left
  // (idle keep-alive HTTP connections).
  auto timer = std::make_shared<net::steady_timer>(impl_->ioc);
  net::post(impl_->ioc, [impl = impl_.get(), timer] {
    impl->listener->close();
    const std::vector<std::shared_ptr<WsSession>> sessions(impl->shared.sessions.begin(),
                                                           impl->shared.sessions.end());
    for (const auto& session : sessions) session->close();
    timer->expires_after(std::chrono::milliseconds(200));
    timer->async_wait([impl](beast::error_code) { impl->ioc.stop(); });
  });
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->shared.sessions.clear();
}

}  // namespace mocap::web
