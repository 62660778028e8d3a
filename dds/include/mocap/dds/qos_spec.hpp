// SPDX-License-Identifier: MIT
// QoS and transport choices as plain data, with no Fast DDS include: the server's config loader fills
// these from YAML (the one source of truth) without depending on DDS; qos.hpp maps them to Fast DDS.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace mocap::dds {

enum class Reliability { kBestEffort, kReliable };
enum class History { kKeepLast, kKeepAll };
enum class Durability { kVolatile, kTransientLocal };

/// QoS of one topic, used alike for its writers and readers.
struct QosSpec {
  Reliability reliability = Reliability::kBestEffort;
  History history = History::kKeepLast;
  /// keep_last: samples kept per instance; keep_all: samples in flight per instance (the reliable
  /// window; keep it below the SHM port queue, about 400, or drops stall until the next heartbeat).
  int depth = 1;
  Durability durability = Durability::kVolatile;
  /// Reliable writers: the default 3 s heartbeat stalls a reader for seconds after any drop.
  int heartbeat_ms = 5;
  /// Reliable keep_all writers: how long write() may block on a full window before it fails.
  int max_blocking_ms = 1000;
  /// Keys per writer/reader; Fast DDS silently drops keys beyond its default of 10.
  int max_instances = 256;
  /// Hot standby (docs/deployment.md): set, ownership is EXCLUSIVE and this is a writer's strength, so a
  /// reader takes each instance from its strongest live writer only; unset, SHARED. Ownership must be the
  /// same kind on both sides or they do not match.
  std::optional<int> ownership_strength = std::nullopt;
  /// AUTOMATIC liveliness: a writer announces itself at least this often (s) and a reader counts it dead
  /// after this long without news, which hands an EXCLUSIVE instance to the next writer; 0: infinite.
  double liveliness_lease_s = 0.0;
};

enum class TransportKind {
  kShm,              ///< shared memory only: same host, fastest, no network traffic at all
  kUdp,              ///< UDPv4 on whitelisted interfaces, discovery by initial peers
  kDiscoveryServer,  ///< UDPv4 client of a Fast DDS discovery server
};

/// DDS-Security (docs/security.md): PKI-DH authentication, AES-GCM-GMAC cryptography and
/// Access-Permissions, all three or none. The protection of each topic is the governance's. Paths are
/// absolute (the configuration loader resolves them and checks the files).
struct SecuritySpec {
  bool enabled = false;
  std::string identity_ca;     ///< PEM: the CA every participant's certificate must chain to
  std::string certificate;     ///< PEM: this participant's identity, issued by identity_ca
  std::string private_key;     ///< PEM: the key of `certificate`, unencrypted
  std::string permissions_ca;  ///< PEM: the CA that signed the governance and every permissions document
  std::string governance;      ///< S/MIME signed governance (config/security/governance.xml)
  std::string permissions;     ///< S/MIME signed permissions: the grant of this participant's subject
};

/// How a participant reaches its peers and protects what it sends them.
struct TransportSpec {
  TransportKind kind = TransportKind::kShm;
  std::vector<std::string> interfaces{"127.0.0.1"};     ///< UDP interface whitelist
  std::vector<std::string> initial_peers{"127.0.0.1"};  ///< UDP unicast discovery peers
  std::string server_address = "127.0.0.1";             ///< discovery server
  int server_port = 11811;
  /// fast-discovery-server -i 0 uses this prefix.
  std::string server_guid_prefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";
  SecuritySpec security;  ///< off: every participant of the domain reads and writes everything
  /// The DDS partition of every publisher and subscriber: participants on one network match only within
  /// theirs (a studio, an actor). Empty: the default partition.
  std::string partition;
  /// The lease (s) this participant announces: peers drop it, and unmatch its endpoints, after that long
  /// without news. 0: Fast DDS's 20 s. A hot-standby daemon sets its liveliness lease here too, because
  /// in Fast DDS 2.9 any live AUTOMATIC writer keeps a dead one of another participant alive in a reader
  /// (eProsima/Fast-DDS#4373; fixed by #4501 in the 2.6, 2.10, 2.12 and 2.13 series, not in Debian 12's
  /// 2.9.1): there only the unmatch hands the dead writer's instances to the next.
  double lease_s = 0.0;
};

// The YAML spellings (config/README.md).
inline const char* to_string(Reliability v) {
  return v == Reliability::kReliable ? "reliable" : "best_effort";
}
inline const char* to_string(History v) { return v == History::kKeepAll ? "keep_all" : "keep_last"; }
inline const char* to_string(Durability v) {
  return v == Durability::kTransientLocal ? "transient_local" : "volatile";
}
inline const char* to_string(TransportKind v) {
  switch (v) {
    case TransportKind::kShm:
      return "shm";
    case TransportKind::kUdp:
      return "udp";
    case TransportKind::kDiscoveryServer:
      return "discovery_server";
  }
  return "?";
}

}  // namespace mocap::dds
