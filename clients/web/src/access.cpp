// SPDX-License-Identifier: MIT
#include "access.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>

namespace mocap::web {

namespace {

constexpr std::size_t kMinTokenLength = 32;
constexpr std::size_t kMaxTokenLength = 256;

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); });
  return out;
}

bool is_token_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '~' || c == '-';
}

/// A DNS name (letters, digits, '-' and '.', each label 1 to 63 characters) or an IPv4 address.
bool is_host_name(std::string_view name) {
  if (name.empty() || name.size() > 253) return false;
  std::size_t label = 0;
  for (const char c : name) {
    if (c == '.') {
      if (label == 0) return false;
      label = 0;
    } else if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-') {
      if (++label > 63) return false;
    } else {
      return false;
    }
  }
  return label > 0;
}

bool is_bracketed_ipv6(std::string_view name) {
  if (name.size() < 3 || name.front() != '[' || name.back() != ']') return false;
  const std::string inner(name.substr(1, name.size() - 2));
  std::array<unsigned char, 16> buffer{};
  return inet_pton(AF_INET6, inner.c_str(), buffer.data()) == 1;
}

struct HostRule {
  std::string name;  // lower case; IPv6 in brackets
  std::optional<std::uint16_t> port;
};

std::optional<HostRule> parse_host_rule(std::string_view rule) {
  const std::string text = lower(rule);
  const auto bracket = text.rfind(']');
  const auto colon = text.rfind(':');
  HostRule parsed;
  std::string_view name = text;
  if (colon != std::string::npos && (bracket == std::string::npos || colon > bracket)) {
    const std::string_view port_text = std::string_view(text).substr(colon + 1);
    unsigned port = 0;
    const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (ec != std::errc{} || end != port_text.data() + port_text.size() || port == 0 || port > 65535) {
      return std::nullopt;
    }
    parsed.port = static_cast<std::uint16_t>(port);
    name = name.substr(0, colon);
  }
  if (!is_host_name(name) && !is_bracketed_ipv6(name)) return std::nullopt;
  parsed.name = name;
  return parsed;
}

/// Equal, in a time that depends on the secret's length only (not on where a guess first differs).
bool same_secret(std::string_view guess, std::string_view secret) {
  std::size_t difference = guess.size() ^ secret.size();
  for (std::size_t i = 0; i < secret.size(); ++i) {
    const auto g = i < guess.size() ? static_cast<unsigned char>(guess[i]) : 0U;
    difference |= g ^ static_cast<unsigned char>(secret[i]);
  }
  return difference == 0;
}

[[noreturn]] void token_error(const std::filesystem::path& file, const std::string& message) {
  throw TokenFileError(file, message);
}

}  // namespace

TokenFileError::TokenFileError(std::filesystem::path file, std::string message)
    : std::runtime_error(file.string() + ": " + message),
      file_(std::move(file)),
      message_(std::move(message)) {}

bool is_loopback_address(const std::string& address) {
  std::array<unsigned char, 16> bytes{};
  if (inet_pton(AF_INET, address.c_str(), bytes.data()) == 1) return bytes[0] == 127;
  if (inet_pton(AF_INET6, address.c_str(), bytes.data()) != 1) return false;
  constexpr std::array<unsigned char, 16> kLoopback{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
  constexpr std::array<unsigned char, 12> kMappedV4{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
  return bytes == kLoopback ||
         (std::equal(kMappedV4.begin(), kMappedV4.end(), bytes.begin()) && bytes[12] == 127);
}

std::vector<std::string> default_hosts(const std::string& bind) {
  std::array<unsigned char, 16> bytes{};
  const bool v6 = inet_pton(AF_INET6, bind.c_str(), bytes.data()) == 1;
  const bool wildcard = bind == "0.0.0.0" || (v6 && bytes == std::array<unsigned char, 16>{});
  if (wildcard) return {"localhost", "127.0.0.1", "[::1]"};
  if (!v6) return {"localhost", bind};
  std::array<char, INET6_ADDRSTRLEN> text{};
  inet_ntop(AF_INET6, bytes.data(), text.data(), text.size());  // as a browser writes it in Host
  return {"localhost", "[" + std::string(text.data()) + "]"};
}

std::optional<std::string> host_rule_problem(std::string_view rule) {
  if (parse_host_rule(rule)) return std::nullopt;
  return "not a host name, IPv4 address or [IPv6] address, with an optional :PORT (1-65535)";
}

AccessPolicy::AccessPolicy(const AccessRules& rules, std::uint16_t port)
    : allow_no_origin_(rules.allow_no_origin), token_(rules.token) {
  for (const auto& text : rules.hosts) {
    const auto rule = parse_host_rule(text);
    if (!rule) continue;  // main() refuses such a rule on the command line
    const std::uint16_t p = rule->port.value_or(port);
    hosts_.insert(rule->name + ":" + std::to_string(p));
    // Browsers leave the default port out of Host: http's 80, or 443 behind a TLS proxy.
    if (p == 80 || p == 443) hosts_.insert(rule->name);
  }
}

std::optional<std::string> AccessPolicy::host_problem(std::string_view host) const {
  if (host.empty()) return "no Host header";
  if (hosts_.contains(lower(host))) return std::nullopt;
  return "Host not allowed (mocap-web --allow-host NAME[:PORT] adds one)";
}

std::optional<std::string> AccessPolicy::origin_problem(std::string_view origin,
                                                        std::string_view host) const {
  if (origin.empty()) {
    if (allow_no_origin_) return std::nullopt;
    return "a WebSocket without Origin (not from a browser) needs mocap-web --allow-no-origin";
  }
  const auto o = lower(origin);
  const auto h = lower(host);
  if (o == "http://" + h || o == "https://" + h) return std::nullopt;
  return "cross-origin WebSocket refused: only the page's own origin may connect";
}

std::optional<std::string> AccessPolicy::token_problem(std::string_view protocols) const {
  if (token_.empty()) return std::nullopt;
  std::optional<std::string_view> offered;
  for (const auto protocol : subprotocols(protocols)) {
    if (!protocol.starts_with(kTokenPrefix)) continue;
    if (offered) return "more than one access token offered";
    offered = protocol.substr(kTokenPrefix.size());
  }
  if (!offered)
    return "this mocap-web needs its access token: open the page as http://HOST:PORT/#token=TOKEN";
  if (!same_secret(*offered, token_)) return "wrong access token";
  return std::nullopt;
}

std::vector<std::string_view> subprotocols(std::string_view header) {
  std::vector<std::string_view> out;
  while (!header.empty()) {
    const auto comma = header.find(',');
    auto item = header.substr(0, comma);
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string read_token_file(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) token_error(file, std::string("cannot read the token file: ") + std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    token_error(file, "the token file is not a regular file");
  if ((st.st_mode & (S_IROTH | S_IWOTH)) != 0) {
    token_error(file, "the token file may be read or written by others: chmod o-rw it (e.g. chmod 600)");
  }
  if (st.st_size > static_cast<off_t>(kMaxTokenLength + 2)) {
    token_error(file, "the token file is longer than one token of at most " +
                          std::to_string(kMaxTokenLength) + " characters");
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  const auto got = ::read(fd, text.data(), text.size());
  if (got < 0) token_error(file, std::string("cannot read the token file: ") + std::strerror(errno));
  text.resize(static_cast<std::size_t>(got));
  if (text.ends_with('\n')) text.pop_back();
  if (text.ends_with('\r')) text.pop_back();
  if (text.size() < kMinTokenLength || text.size() > kMaxTokenLength) {
    token_error(file, "the token must be one line of " + std::to_string(kMinTokenLength) + " to " +
                          std::to_string(kMaxTokenLength) + " characters (e.g. openssl rand -hex 32)");
  }
  if (!std::all_of(text.begin(), text.end(), is_token_char)) {
    token_error(file, "the token may hold only A-Z a-z 0-9 . _ ~ - (e.g. openssl rand -hex 32)");
  }
  return text;
}

}  // namespace mocap::web
