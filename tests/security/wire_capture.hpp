// SPDX-License-Identifier: MIT
// What crosses the loopback interface: an AF_PACKET socket on `lo` (root or CAP_NET_RAW) that looks into
// every IPv4 UDP datagram to or from one DDS domain's ports for given byte strings, the way an eavesdropper
// on the network would. PKI-DH's handshake messages are counted apart: DDS-Security sends them in clear by
// design (the certificate and the signed permissions document, with its topic names, are what the peer
// authenticates), so a name found there is expected and a name found anywhere else is a leak.
#pragma once

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace mocap::test {

class WireCapture {
 public:
  /// What was seen so far.
  struct Counts {
    std::size_t datagrams = 0;                ///< UDP datagrams of the domain
    std::size_t bytes = 0;                    ///< their UDP payload bytes
    std::size_t handshakes = 0;               ///< datagrams carrying a PKI-DH handshake message
    std::vector<std::size_t> hits;            ///< datagrams other than handshakes containing each needle
    std::vector<std::size_t> handshake_hits;  ///< handshake datagrams containing each needle
    unsigned drops = 0;                       ///< packets the kernel dropped because the socket was full
  };

  /// Starts capturing datagrams whose source or destination port is one of `domain`'s (7400 + 250 ×
  /// domain, 250 ports), counting those that contain each of `needles`.
  WireCapture(int domain, std::vector<std::string> needles)
      : first_port_(7400 + 250 * domain),
        needles_(std::move(needles)),
        hits_(needles_.size(), 0),
        handshake_hits_(needles_.size(), 0) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_IP));
    if (fd_ < 0) {
      error_ =
          std::string("cannot open an AF_PACKET socket (needs root or CAP_NET_RAW): ") + std::strerror(errno);
      return;
    }
    const int buffer = 32 << 20;  // a whole BROAD replay arrives in a few seconds
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &buffer, sizeof buffer);
    sockaddr_ll address{};
    address.sll_family = AF_PACKET;
    address.sll_protocol = htons(ETH_P_IP);
    address.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    if (address.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      error_ = std::string("cannot bind to lo: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { run(); });
  }
  ~WireCapture() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  WireCapture(const WireCapture&) = delete;
  WireCapture& operator=(const WireCapture&) = delete;

  /// Why nothing can be captured, or nullopt.
  [[nodiscard]] const std::optional<std::string>& error() const { return error_; }

  [[nodiscard]] Counts counts() const {
    std::lock_guard lock(mutex_);
    Counts c{datagrams_, bytes_, handshakes_, hits_, handshake_hits_, 0};
    tpacket_stats stats{};
    socklen_t size = sizeof stats;
    if (fd_ >= 0 && ::getsockopt(fd_, SOL_PACKET, PACKET_STATISTICS, &stats, &size) == 0)
      drops_ += stats.tp_drops;
    c.drops = drops_;
    return c;
  }

 private:
  void run() {
    std::vector<unsigned char> packet(1 << 16);
    while (!stop_.load()) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      // On lo a packet is seen going out and coming in: each datagram counts twice, which is the same
      // for every needle.
      const ssize_t n = ::recv(fd_, packet.data(), packet.size(), 0);
      if (n > 0)
        inspect(std::string_view(reinterpret_cast<const char*>(packet.data()), static_cast<std::size_t>(n)));
    }
  }

  /// `frame`: an IPv4 packet (SOCK_RAW on lo delivers the 14-byte Ethernet header first).
  void inspect(std::string_view frame) {
    if (frame.size() < sizeof(ether_header)) return;
    frame.remove_prefix(sizeof(ether_header));
    if (frame.size() < sizeof(iphdr)) return;
    iphdr ip{};
    std::memcpy(&ip, frame.data(), sizeof ip);
    const std::size_t ip_bytes = ip.ihl * 4U;
    if (ip.protocol != IPPROTO_UDP || frame.size() < ip_bytes + sizeof(udphdr)) return;
    udphdr udp{};
    std::memcpy(&udp, frame.data() + ip_bytes, sizeof udp);
    const int source = ntohs(udp.source);
    const int destination = ntohs(udp.dest);
    const auto ours = [this](int port) { return port >= first_port_ && port < first_port_ + 250; };
    if (!ours(source) && !ours(destination)) return;
    const std::string_view payload = frame.substr(ip_bytes + sizeof(udphdr));
    std::lock_guard lock(mutex_);
    ++datagrams_;
    bytes_ += payload.size();
    // The class id of every PKI-DH handshake token (+Req, +Reply, +Final), a CDR string in clear.
    const bool handshake = payload.find("DDS:Auth:PKI-DH:1.0+") != std::string_view::npos;
    handshakes_ += handshake ? 1 : 0;
    auto& hits = handshake ? handshake_hits_ : hits_;
    for (std::size_t i = 0; i < needles_.size(); ++i) {
      if (payload.find(needles_[i]) != std::string_view::npos) ++hits[i];
    }
  }

  int first_port_;
  std::vector<std::string> needles_;
  int fd_ = -1;
  std::optional<std::string> error_;
  mutable std::mutex mutex_;
  std::size_t datagrams_ = 0;
  std::size_t bytes_ = 0;
  std::size_t handshakes_ = 0;
  std::vector<std::size_t> hits_;
  std::vector<std::size_t> handshake_hits_;
  mutable unsigned drops_ = 0;  ///< PACKET_STATISTICS resets on every read
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace mocap::test
