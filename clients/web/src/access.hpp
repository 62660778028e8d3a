// SPDX-License-Identifier: MIT
// Who may use mocap-web (docs/web.md, "Who may connect"): the Host allow-list, which a DNS-rebinding page
// cannot pass because its Host is its own name; the Origin of a WebSocket, which must be the page's own
// origin; and the access token, which the page offers as a WebSocket subprotocol. Plain string checks on
// untrusted header values, without Beast, so that they are unit-tested on their own.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mocap::web {

/// The subprotocol the page offers and mocap-web selects; the token travels as "mocap-token.<token>".
inline constexpr std::string_view kSubprotocol = "mocap-web";
inline constexpr std::string_view kTokenPrefix = "mocap-token.";

struct AccessRules {
  /// Host names (or addresses; IPv6 in brackets) the page may be reached by, each optionally with ":PORT"
  /// (a tunnel or proxy in front); without a port, mocap-web's own. Checked by host_rule_problem().
  std::vector<std::string> hosts;
  bool allow_no_origin = false;  ///< accept a WebSocket without Origin (a script, not a browser)
  std::string token;             ///< required to open the WebSocket; empty: none
};

/// True for 127.0.0.0/8, ::1 and ::ffff:127.0.0.0/104: only this host can reach such an address.
[[nodiscard]] bool is_loopback_address(const std::string& address);
/// The hosts allowed without --allow-host when listening on `bind`: that address and localhost, and for a
/// wildcard (0.0.0.0, ::) the loopback addresses (the others of the host are named with --allow-host).
[[nodiscard]] std::vector<std::string> default_hosts(const std::string& bind);

/// Why `rule` is not usable as an --allow-host value, or nullopt.
[[nodiscard]] std::optional<std::string> host_rule_problem(std::string_view rule);

class AccessPolicy {
 public:
  /// `port`: the one mocap-web listens on (known once it listens, for --port 0).
  AccessPolicy(const AccessRules& rules, std::uint16_t port);

  /// Why a request with this Host header is refused, or nullopt.
  [[nodiscard]] std::optional<std::string> host_problem(std::string_view host) const;
  /// Why a WebSocket with this Origin (empty: none sent) is refused, or nullopt; `host` is the request's
  /// Host, already allowed: the origin must be the page's own, http:// or https:// (a proxy) + Host.
  [[nodiscard]] std::optional<std::string> origin_problem(std::string_view origin,
                                                          std::string_view host) const;
  /// Why a WebSocket offering these subprotocols (the Sec-WebSocket-Protocol header) is refused for its
  /// token, or nullopt. Takes the same time whatever the guess, for a guess of any length.
  [[nodiscard]] std::optional<std::string> token_problem(std::string_view protocols) const;
  [[nodiscard]] bool token_required() const { return !token_.empty(); }
  /// The Host header values accepted, sorted (for the log).
  [[nodiscard]] const std::set<std::string>& hosts() const { return hosts_; }

 private:
  std::set<std::string> hosts_;  // lower case, as a Host header spells them
  bool allow_no_origin_;
  std::string token_;
};

/// The subprotocols of a Sec-WebSocket-Protocol header, comma-separated, blanks around them dropped.
[[nodiscard]] std::vector<std::string_view> subprotocols(std::string_view header);

/// Why a token file was refused; what() is "FILE: message", the form of a configuration error.
class TokenFileError : public std::runtime_error {
 public:
  TokenFileError(std::filesystem::path file, std::string message);
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  std::filesystem::path file_;
  std::string message_;
};

/// The access token in `file`: read once, one line (a final newline is dropped), 32 to 256 characters of
/// A-Z a-z 0-9 . _ ~ - (safe in a URL fragment and in a subprotocol), from a regular file that others may
/// neither read nor write. Throws TokenFileError otherwise.
[[nodiscard]] std::string read_token_file(const std::filesystem::path& file);

}  // namespace mocap::web
