// SPDX-License-Identifier: MIT
#include "mocap/dds/qos.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

namespace mocap::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace {

frtps::Locator_t udp_locator(const std::string& address, int port) {
  frtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  if (!frtps::IPLocator::setIPv4(locator, address)) {
    throw std::invalid_argument("not an IPv4 address: '" + address + "'");
  }
  if (port > 0) locator.port = static_cast<uint32_t>(port);
  return locator;
}

std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp_transport(const TransportSpec& t) {
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  for (const auto& address : t.interfaces) udp->interfaceWhiteList.push_back(address);
  return udp;
}

/// The builtin plugins of DDS-Security, configured by participant properties (Fast DDS's names); files are
/// file:// URIs of absolute paths.
void apply_security(fdds::DomainParticipantQos& qos, const SecuritySpec& security) {
  if (!security.enabled) return;
  auto& properties = qos.properties().properties();
  const auto set = [&](const char* name, const std::string& value) { properties.emplace_back(name, value); };
  const auto file = [](const std::string& path) { return "file://" + path; };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", file(security.identity_ca));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(security.certificate));
  set("dds.sec.auth.builtin.PKI-DH.private_key", file(security.private_key));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(security.permissions_ca));
  set("dds.sec.access.builtin.Access-Permissions.governance", file(security.governance));
  set("dds.sec.access.builtin.Access-Permissions.permissions", file(security.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

template <class Qos>
void apply_common(Qos& qos, const QosSpec& spec) {
  qos.reliability().kind = spec.reliability == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                                      : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = spec.durability == Durability::kTransientLocal
                              ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                              : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind =
      spec.history == History::kKeepAll ? fdds::KEEP_ALL_HISTORY_QOS : fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = spec.depth;
  // Fast DDS rejects max_samples < max_instances * max_samples_per_instance.
  qos.resource_limits().max_instances = spec.max_instances;
  qos.resource_limits().max_samples_per_instance = spec.depth;
  qos.resource_limits().max_samples = spec.max_instances * spec.depth;
  qos.resource_limits().allocated_samples = std::min(qos.resource_limits().max_samples, 100);
  qos.ownership().kind = spec.ownership_strength ? fdds::EXCLUSIVE_OWNERSHIP_QOS : fdds::SHARED_OWNERSHIP_QOS;
  if (spec.liveliness_lease_s > 0.0) {
    qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(spec.liveliness_lease_s);
  }
}

}  // namespace

fdds::DomainParticipantQos participant_qos(const TransportSpec& transport, const std::string& name) {
  fdds::DomainParticipantQos qos;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  // A late joiner otherwise sometimes waits for the 3 s periodic announcement: the few initial ones
  // can reach a peer before its receive ports are ready.
  auto& announcements = qos.wire_protocol().builtin.discovery_config.initial_announcements;
  announcements.count = 10;
  announcements.period = eprosima::fastrtps::Duration_t(0, 50'000'000);
  // And a participant that missed a peer's answer to them hears the peer's next periodic announcement:
  // with Fast DDS's 3 s, a viewer saw a restarted mocapd's first status 1.9 s to over 10 s after it started
  // (tests/dds/measure_restart_status.py); with 0.5 s, 0.6 s (docs/results/2026-12-restart-status.md).
  constexpr double kAnnouncementPeriodS = 0.5;
  qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(kAnnouncementPeriodS);
  if (transport.lease_s > 0.0) {
    auto& discovery = qos.wire_protocol().builtin.discovery_config;
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(transport.lease_s);
    // Four announcements per lease: one lost datagram never makes a live participant look dead.
    discovery.leaseDuration_announcementperiod =
        eprosima::fastrtps::Duration_t(std::min(transport.lease_s / 4.0, kAnnouncementPeriodS));
  }
  switch (transport.kind) {
    case TransportKind::kShm:
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      break;
    case TransportKind::kUdp:
      qos.transport().user_transports.push_back(udp_transport(transport));
      for (const auto& peer : transport.initial_peers) {
        qos.wire_protocol().builtin.initialPeersList.push_back(udp_locator(peer, 0));
      }
      break;
    case TransportKind::kDiscoveryServer: {
      qos.transport().user_transports.push_back(udp_transport(transport));
      auto& discovery = qos.wire_protocol().builtin.discovery_config;
      discovery.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
      eprosima::fastdds::rtps::RemoteServerAttributes server;
      if (!server.ReadguidPrefix(transport.server_guid_prefix.c_str())) {
        throw std::invalid_argument("not a GUID prefix: '" + transport.server_guid_prefix + "'");
      }
      server.metatrafficUnicastLocatorList.push_back(
          udp_locator(transport.server_address, transport.server_port));
      discovery.m_DiscoveryServers.push_back(server);
      break;
    }
  }
  apply_security(qos, transport.security);
  return qos;
}

fdds::DataWriterQos writer_qos(const QosSpec& spec) {
  fdds::DataWriterQos qos;
  apply_common(qos, spec);
  if (spec.ownership_strength)
    qos.ownership_strength().value = static_cast<uint32_t>(*spec.ownership_strength);
  if (spec.liveliness_lease_s > 0.0) {
    // Four announcements per lease: one lost datagram never makes a live writer look dead.
    qos.liveliness().announcement_period = eprosima::fastrtps::Duration_t(spec.liveliness_lease_s / 4.0);
  }
  // No writer-side content filtering: every mocap reader has a filter (WellFormedFilter), which a writer
  // would otherwise run on its own samples, once per matched reader, on its hot path.
  qos.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig::fixed_size_configuration(0);
  if (spec.reliability == Reliability::kReliable) {
    const auto hb = std::chrono::milliseconds(spec.heartbeat_ms);
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(
        static_cast<int32_t>(hb.count() / 1000), static_cast<uint32_t>((hb.count() % 1000) * 1000000));
    qos.reliability().max_blocking_time =
        eprosima::fastrtps::Duration_t(static_cast<double>(spec.max_blocking_ms) * 1e-3);
  }
  return qos;
}

fdds::DataReaderQos reader_qos(const QosSpec& spec) {
  fdds::DataReaderQos qos;
  apply_common(qos, spec);
  return qos;
}

}  // namespace mocap::dds
