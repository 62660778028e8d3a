// SPDX-License-Identifier: MIT
// Boost.Beast lives here and nowhere else. One I/O thread runs every socket, so the session set and the
// per-browser queues need no locks; broadcast() posts onto that thread.
#include "web_server.hpp"

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

namespace mocap::web {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr std::size_t kMaxQueuedMessages = 64;  // per browser; beyond this new messages are dropped
constexpr std::size_t kMaxRequestBody = 8 * 1024;
constexpr std::size_t kMaxMessage = 64 * 1024;
constexpr auto kHttpIdleTimeout = std::chrono::seconds(30);
constexpr const char* kServerName = "mocap-web";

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

class WsSession;

/// What the sessions share; touched only on the I/O thread (the counters are read elsewhere).
struct Shared {
  FileMap files;
  WebServer::MessageHandler on_message;
  WebServer::WelcomeHandler on_welcome;
  std::set<std::shared_ptr<WsSession>> sessions;
  std::atomic<std::size_t> client_count{0};
  std::atomic<std::uint64_t> dropped{0};
};

/// One browser's WebSocket: a read loop for its commands and a queue of messages to write, one at a time.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Shared& shared) : ws_(std::move(socket)), shared_(shared) {}

  void run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& response) { response.set(http::field::server, kServerName); }));
    ws_.read_message_max(kMaxMessage);
    ws_.async_accept(request, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  void send(const std::shared_ptr<const std::string>& text) {
    if (closing_) return;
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
    if (ec) return;
    shared_.sessions.insert(shared_from_this());
    ++shared_.client_count;
    ws_.text(true);
    for (auto& message : shared_.on_welcome()) send(std::make_shared<const std::string>(std::move(message)));
    read();
  }

  void read() { ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this())); }

  void on_read(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) {
      forget();
      return;
    }
    if (ws_.got_text()) {
      auto reply = shared_.on_message(beast::buffers_to_string(buffer_.data()));
      if (!reply.empty()) send(std::make_shared<const std::string>(std::move(reply)));
    }
    buffer_.consume(buffer_.size());
    read();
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
    if (shared_.sessions.erase(shared_from_this()) > 0) --shared_.client_count;
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool closing_ = false;
  Shared& shared_;
};

using Response = http::response<http::string_body>;

Response text_response(const http::request<http::string_body>& request, http::status status,
                       std::string text) {
  Response response{status, request.version()};
  response.set(http::field::server, kServerName);
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(request.keep_alive());
  response.body() = std::move(text) + "\n";
  response.prepare_payload();
  return response;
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
  response.set(http::field::server, kServerName);
  response.set(http::field::content_type, it->second.type);
  response.set(http::field::cache_control, "no-store");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  if (request.method() == http::verb::head) {
    response.content_length(body->size());
  } else {
    response.body() = std::move(*body);
    response.prepare_payload();
  }
  return response;
}

/// A WebSocket is only accepted from the page's own origin (or from a client that sends none, like a
/// script): another site open in the same browser must not send commands to the daemon.
bool same_origin(const http::request<http::string_body>& request) {
  const auto origin = view(request[http::field::origin]);
  if (origin.empty()) return true;
  const auto host = view(request[http::field::host]);
  return !host.empty() && origin == "http://" + std::string(host);
}

/// One HTTP connection: requests in turn (keep-alive), until it upgrades to a WebSocket at /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Shared& shared) : stream_(std::move(socket)), shared_(shared) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(kMaxRequestBody);
    stream_.expires_after(kHttpIdleTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

 private:
  void on_read(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    auto request = parser_->release();
    if (websocket::is_upgrade(request)) {
      if (target_path(request.target()) != "/ws") {
        respond(text_response(request, http::status::not_found, "WebSocket only at /ws"));
      } else if (!same_origin(request)) {
        respond(text_response(request, http::status::forbidden, "cross-origin WebSocket refused"));
      } else {
        stream_.expires_never();
        std::make_shared<WsSession>(stream_.release_socket(), shared_)->run(std::move(request));
      }
      return;
    }
    respond(file_response(request, shared_.files));
  }

  void respond(Response&& response) {
    auto held = std::make_shared<Response>(std::move(response));
    http::async_write(stream_, *held, [self = shared_from_this(), held](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (held->need_eof()) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      self->read();
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  Shared& shared_;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint, Shared& shared)
      : ioc_(ioc), acceptor_(ioc), shared_(shared) {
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
  }

 private:
  void on_accept(beast::error_code ec, tcp::socket socket) {
    if (!acceptor_.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(std::move(socket), shared_)->read();
    accept();
  }

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  Shared& shared_;
};

}  // namespace

struct WebServer::Impl {
  // Declared first, destroyed last: the handlers still queued in it hold sessions whose sockets need it.
  net::io_context ioc{1};
  Shared shared;
  std::shared_ptr<Listener> listener;
  std::thread thread;
  bool stopped = false;
};

WebServer::WebServer(const WebServerOptions& options, MessageHandler on_message, WelcomeHandler on_welcome)
    : impl_(std::make_unique<Impl>()) {
  beast::error_code ec;
  const auto address = net::ip::make_address(options.bind, ec);
  if (ec) throw ListenError("'" + options.bind + "' is not an IPv4 or IPv6 address");
  impl_->shared.files = scan(options.root);
  impl_->shared.on_message = std::move(on_message);
  impl_->shared.on_welcome = std::move(on_welcome);
  impl_->listener =
      std::make_shared<Listener>(impl_->ioc, tcp::endpoint(address, options.port), impl_->shared);
  impl_->listener->accept();
  impl_->thread = std::thread([impl = impl_.get()] { impl->ioc.run(); });
}

WebServer::~WebServer() { stop(); }

std::uint16_t WebServer::port() const { return impl_->listener->port(); }
std::size_t WebServer::file_count() const { return impl_->shared.files.size(); }
std::size_t WebServer::client_count() const { return impl_->shared.client_count.load(); }
std::uint64_t WebServer::dropped_count() const { return impl_->shared.dropped.load(); }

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
