// SPDX-License-Identifier: MIT
// The web server's I/O thread survives its handlers (web_server.hpp): a std::exception from the message or
// welcome handler is caught, counted and answered, and the connection stays; anything else ends the
// thread through on_failure instead of std::terminate. With Beast's own WebSocket client on 127.0.0.1.
#include "web_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace mocap::web {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class Client {
 public:
  explicit Client(std::uint16_t port) : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.set_option(websocket::stream_base::decorator([port](websocket::request_type& request) {
      request.set(beast::http::field::origin, "http://127.0.0.1:" + std::to_string(port));
    }));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/ws");
  }
  void send(const std::string& text) { ws_.write(net::buffer(text)); }
  std::string exchange(const std::string& text) {
    send(text);
    return read();
  }
  std::string read() {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    return beast::buffers_to_string(buffer.data());
  }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
};

using MessageHandler = std::function<std::string(const std::string&)>;
using WelcomeHandler = std::function<std::vector<std::string>()>;

struct Server {
  explicit Server(MessageHandler on_message, WelcomeHandler on_welcome = {},
                  std::function<void()> on_failure = {})
      : web(options(), handlers(std::move(on_message), std::move(on_welcome), std::move(on_failure))) {}

  static WebServerOptions options() {
    WebServerOptions o;
    o.port = 0;
    o.root = MOCAP_WEB_PAGE_DIR;
    o.access.hosts = default_hosts("127.0.0.1");
    return o;
  }
  static WebServerHandlers handlers(MessageHandler on_message, WelcomeHandler on_welcome,
                                    std::function<void()> on_failure) {
    WebServerHandlers h;
    h.on_message = std::move(on_message);
    h.on_welcome = on_welcome ? std::move(on_welcome) : [] { return std::vector<std::string>{"welcome"}; };
    h.refusal = [](std::string_view reason) { return "refused: " + std::string(reason); };
    h.on_failure = std::move(on_failure);
    return h;
  }

  WebServer web;
};

TEST(WebServerThread, AThrowingMessageHandlerIsAnsweredAndTheConnectionStays) {
  Server server([](const std::string& text) -> std::string {
    if (text == "throw") throw std::runtime_error("bad \xff input");
    return "echo " + text;
  });
  Client client(server.web.port());
  EXPECT_EQ(client.read(), "welcome");
  EXPECT_EQ(client.exchange("a"), "echo a");
  const auto reply = client.exchange("throw");
  EXPECT_NE(reply.find("refused: mocap-web could not handle this message: bad \\xff input"),
            std::string::npos)
      << reply;
  EXPECT_EQ(client.exchange("b"), "echo b") << "the same connection still serves";
  Client other(server.web.port());
  EXPECT_EQ(other.read(), "welcome");
  EXPECT_EQ(other.exchange("c"), "echo c");
  const auto counters = server.web.counters();
  EXPECT_EQ(counters.handler_errors, 1u);
  EXPECT_EQ(counters.bad_messages, 1u);
  EXPECT_EQ(counters.browsers, 2u);
  EXPECT_FALSE(server.web.failure());
}

TEST(WebServerThread, AThrowingWelcomeHandlerIsCounted) {
  std::atomic<int> welcomes{0};
  Server server([](const std::string& text) { return "echo " + text; },
                [&welcomes]() -> std::vector<std::string> {
                  if (welcomes++ == 0) throw std::runtime_error("no welcome");
                  return {"welcome"};
                });
  Client first(server.web.port());
  EXPECT_EQ(first.exchange("a"), "echo a");
  Client second(server.web.port());
  EXPECT_EQ(second.read(), "welcome");
  EXPECT_EQ(server.web.counters().handler_errors, 1u);
}

TEST(WebServerThread, AnythingElseEndsTheThreadThroughOnFailure) {
  std::atomic<bool> told{false};
  Server server([](const std::string&) -> std::string { throw 42; }, {}, [&told] { told = true; });
  Client client(server.web.port());
  EXPECT_EQ(client.read(), "welcome");
  client.send("x");  // no answer comes: what matters is what the server reports
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!told && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(told);
  ASSERT_TRUE(server.web.failure());
  EXPECT_NE(server.web.failure()->find("not a std::exception"), std::string::npos) << *server.web.failure();
  server.web.stop();  // and it still stops cleanly
}

}  // namespace
}  // namespace mocap::web
