// SPDX-License-Identifier: MIT
// Who may connect to mocap-web (access.hpp): the Host allow-list against DNS rebinding, the Origin of a
// WebSocket, the access token in a subprotocol, the token file's checks, and the rate limit's arithmetic.
// The same rules between real processes: http_test.mjs and access_test.mjs.
#include "access.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "token_bucket.hpp"

namespace mocap::web {
namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

AccessPolicy policy(std::vector<std::string> hosts, std::string token = "", bool allow_no_origin = false) {
  return AccessPolicy(
      AccessRules{.hosts = std::move(hosts), .allow_no_origin = allow_no_origin, .token = token}, 8080);
}

TEST(WebAccess, HostsAreComparedWithThePort) {
  const auto p = policy(default_hosts("127.0.0.1"));
  EXPECT_FALSE(p.host_problem("127.0.0.1:8080"));
  EXPECT_FALSE(p.host_problem("localhost:8080"));
  EXPECT_FALSE(p.host_problem("LocalHost:8080")) << "host names are case-insensitive";
  // What a DNS-rebinding page sends: its own name, at our address and port.
  EXPECT_TRUE(p.host_problem("attacker.example:8080"));
  EXPECT_TRUE(p.host_problem("localhost.attacker.example:8080"));
  EXPECT_TRUE(p.host_problem("127.0.0.1.nip.io:8080"));
  EXPECT_TRUE(p.host_problem("localhost:8081")) << "another port is another origin";
  EXPECT_TRUE(p.host_problem("localhost")) << "no port means 80";
  EXPECT_TRUE(p.host_problem("localhost:8080."));
  EXPECT_TRUE(p.host_problem("localhost.:8080"));
  EXPECT_TRUE(p.host_problem("localhost:8080 "));
  EXPECT_TRUE(p.host_problem(""));
  EXPECT_TRUE(p.host_problem(std::string("localhost\0:8080", 15)));
}

TEST(WebAccess, DefaultHostsFollowTheBindAddress) {
  EXPECT_EQ(policy(default_hosts("::1")).hosts(), (std::set<std::string>{"[::1]:8080", "localhost:8080"}));
  EXPECT_EQ(policy(default_hosts("0:0::1")).hosts(), (std::set<std::string>{"[::1]:8080", "localhost:8080"}))
      << "IPv6 as a browser writes it";
  EXPECT_EQ(policy(default_hosts("10.1.2.3")).hosts(),
            (std::set<std::string>{"10.1.2.3:8080", "localhost:8080"}));
  EXPECT_EQ(policy(default_hosts("0.0.0.0")).hosts(),
            (std::set<std::string>{"127.0.0.1:8080", "[::1]:8080", "localhost:8080"}));
  EXPECT_EQ(policy(default_hosts("::")).hosts(),
            (std::set<std::string>{"127.0.0.1:8080", "[::1]:8080", "localhost:8080"}));
}

TEST(WebAccess, AllowedHostsMayNameAPort) {
  const auto p = policy({"viewer.lab", "Tunnel:9000", "proxy.lab:443", "[fe80::1]"});
  EXPECT_FALSE(p.host_problem("viewer.lab:8080"));
  EXPECT_FALSE(p.host_problem("tunnel:9000"));
  EXPECT_TRUE(p.host_problem("tunnel:8080"));
  EXPECT_FALSE(p.host_problem("proxy.lab")) << "a browser leaves the default port out";
  EXPECT_FALSE(p.host_problem("proxy.lab:443"));
  EXPECT_FALSE(p.host_problem("[fe80::1]:8080"));
  for (const char* bad : {"", "a b", "a:0", "a:65536", "a:-1", "a:80x", "a/b", "[::1", "::1", "[nothost]",
                          "a..b", ".a", "a_b", "@", "a:", "xn--\xff"}) {
    EXPECT_TRUE(host_rule_problem(bad)) << bad;
  }
  for (const char* good : {"localhost", "a.b.c", "10.0.0.1:1", "[::1]:65535", "UPPER.case"}) {
    EXPECT_FALSE(host_rule_problem(good)) << good;
  }
}

TEST(WebAccess, OnlyThePagesOwnOriginOpensAWebSocket) {
  const auto p = policy(default_hosts("127.0.0.1"));
  EXPECT_FALSE(p.origin_problem("http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_FALSE(p.origin_problem("http://LOCALHOST:8080", "localhost:8080"));
  EXPECT_FALSE(p.origin_problem("https://localhost:8080", "localhost:8080")) << "behind a TLS proxy";
  EXPECT_TRUE(p.origin_problem("http://localhost:8080", "127.0.0.1:8080")) << "another origin";
  EXPECT_TRUE(p.origin_problem("http://attacker.example", "127.0.0.1:8080"));
  EXPECT_TRUE(p.origin_problem("null", "127.0.0.1:8080")) << "a sandboxed frame or a file";
  EXPECT_TRUE(p.origin_problem("http://127.0.0.1:8080/", "127.0.0.1:8080"));
  EXPECT_TRUE(p.origin_problem("ws://127.0.0.1:8080", "127.0.0.1:8080"));
  const auto missing = p.origin_problem("", "127.0.0.1:8080");
  ASSERT_TRUE(missing);
  EXPECT_NE(missing->find("--allow-no-origin"), std::string::npos) << *missing;
  EXPECT_FALSE(policy({"localhost"}, "", true).origin_problem("", "localhost:8080"));
}

TEST(WebAccess, TheTokenTravelsAsASubprotocol) {
  const auto open = policy({"localhost"});
  EXPECT_FALSE(open.token_required());
  EXPECT_FALSE(open.token_problem(""));
  const auto p = policy({"localhost"}, kToken);
  EXPECT_TRUE(p.token_required());
  EXPECT_FALSE(p.token_problem("mocap-web, mocap-token." + kToken));
  EXPECT_FALSE(p.token_problem(" mocap-token." + kToken + " ,mocap-web"));
  EXPECT_TRUE(p.token_problem(""));
  EXPECT_TRUE(p.token_problem("mocap-web"));
  EXPECT_TRUE(p.token_problem("mocap-token."));
  EXPECT_TRUE(p.token_problem("mocap-token." + kToken.substr(1)));
  EXPECT_TRUE(p.token_problem("mocap-token." + kToken + "0"));
  EXPECT_TRUE(p.token_problem("mocap-token." + kToken.substr(0, 31) + "0"));
  EXPECT_TRUE(p.token_problem("mocap-token.x, mocap-token." + kToken)) << "one token, not a list of guesses";
  EXPECT_TRUE(p.token_problem("MOCAP-TOKEN." + kToken));
  EXPECT_TRUE(p.token_problem(std::string("mocap-token.") + kToken + std::string("\0", 1)));
}

TEST(WebAccess, SubprotocolsAreSplitAtCommas) {
  EXPECT_EQ(subprotocols(" a ,b,,\tc\t, "), (std::vector<std::string_view>{"a", "b", "c"}));
  EXPECT_TRUE(subprotocols("").empty());
  EXPECT_TRUE(subprotocols(" , ,").empty());
}

TEST(WebAccess, LoopbackAddresses) {
  for (const char* a : {"127.0.0.1", "127.0.0.2", "127.255.255.254", "::1", "::ffff:127.0.0.1"}) {
    EXPECT_TRUE(is_loopback_address(a)) << a;
  }
  for (const char* a :
       {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "::2", "::ffff:10.0.0.1", "localhost", ""}) {
    EXPECT_FALSE(is_loopback_address(a)) << a;
  }
}

class TokenFile : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& content, mode_t mode = 0600) {
    std::ofstream(path_, std::ios::binary | std::ios::trunc) << content;
    std::filesystem::permissions(path_, static_cast<std::filesystem::perms>(mode));
    return path_;
  }
  std::string problem(const std::string& content, mode_t mode = 0600) {
    try {
      (void)read_token_file(write(content, mode));
    } catch (const TokenFileError& e) {
      EXPECT_EQ(e.file(), path_);
      EXPECT_EQ(e.what(), path_.string() + ": " + e.message());
      return e.message();
    }
    return {};
  }
  void TearDown() override { std::filesystem::remove(path_); }

  std::filesystem::path path_ =
      std::filesystem::temp_directory_path() / ("mocap-web-token-" + std::to_string(getpid()));
};

TEST_F(TokenFile, OneLineReadOnce) {
  EXPECT_EQ(read_token_file(write(kToken + "\n")), kToken);
  EXPECT_EQ(read_token_file(write(kToken + "\r\n")), kToken);
  EXPECT_EQ(read_token_file(write(kToken, 0400)), kToken);
  EXPECT_EQ(read_token_file(write(kToken, 0640)), kToken) << "the group may read it";
  EXPECT_EQ(read_token_file(write(std::string(256, 'x'))), std::string(256, 'x'));
}

TEST_F(TokenFile, RefusedWithAReason) {
  EXPECT_NE(problem(kToken, 0604).find("others"), std::string::npos);
  EXPECT_NE(problem(kToken, 0602).find("others"), std::string::npos);
  EXPECT_NE(problem("").find("32 to 256"), std::string::npos);
  EXPECT_NE(problem("\n").find("32 to 256"), std::string::npos);
  EXPECT_NE(problem(kToken.substr(1)).find("32 to 256"), std::string::npos);
  EXPECT_NE(problem(std::string(257, 'x')).find("32 to 256"), std::string::npos);
  EXPECT_NE(problem(std::string(5000, 'x')).find("longer"), std::string::npos);
  EXPECT_NE(problem(kToken + "\n\n").find("only"), std::string::npos);
  EXPECT_NE(problem(kToken + " ").find("only"), std::string::npos);
  EXPECT_NE(problem(kToken + ",mocap-web").find("only"), std::string::npos) << "it goes into a header list";
  EXPECT_NE(problem(kToken + "\xff").find("only"), std::string::npos);
  std::filesystem::remove(path_);
  try {
    (void)read_token_file(path_);
    ADD_FAILURE() << "a missing file was read";
  } catch (const TokenFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
  }
  try {
    (void)read_token_file(std::filesystem::temp_directory_path());
    ADD_FAILURE() << "a directory was read";
  } catch (const TokenFileError& e) {
    EXPECT_NE(e.message().find("regular file"), std::string::npos) << e.message();
  }
}

TEST(WebRateLimit, ABurstThenTheSustainedRate) {
  using namespace std::chrono_literals;
  const auto t0 = TokenBucket::Clock::time_point{} + 1h;
  TokenBucket bucket(10, 20, t0);
  int taken = 0;
  for (int i = 0; i < 10'000; ++i) taken += bucket.take(t0) ? 1 : 0;
  EXPECT_EQ(taken, 20) << "the burst, at one instant";
  EXPECT_FALSE(bucket.take(t0 + 99ms));
  EXPECT_TRUE(bucket.take(t0 + 100ms)) << "one more every 1/10 s";
  EXPECT_FALSE(bucket.take(t0 + 150ms));
  taken = 0;
  for (int ms = 200; ms <= 10'100; ms += 10) taken += bucket.take(t0 + std::chrono::milliseconds(ms)) ? 1 : 0;
  EXPECT_EQ(taken, 100) << "10 a second over 10 s";
  EXPECT_FALSE(bucket.take(t0)) << "a clock that goes back gives nothing";
  taken = 0;
  for (int i = 0; i < 100; ++i) taken += bucket.take(t0 + 1h) ? 1 : 0;
  EXPECT_EQ(taken, 20) << "a long pause refills the burst, no more";
}

}  // namespace
}  // namespace mocap::web
