// SPDX-License-Identifier: MIT
// The QoS mapping: explicit transports only, and resource limits that Fast DDS accepts for every key.
#include "mocap/dds/qos.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <gtest/gtest.h>

#include "mocap/server/config.hpp"

namespace mocap::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastdds::rtps;

TEST(Qos, ShmOnlyNeverTheBuiltinPair) {
  const auto q = participant_qos(TransportSpec{}, "t");
  EXPECT_FALSE(q.transport().use_builtin_transports);
  ASSERT_EQ(q.transport().user_transports.size(), 1u);
  EXPECT_NE(std::dynamic_pointer_cast<frtps::SharedMemTransportDescriptor>(q.transport().user_transports[0]),
            nullptr);
}

TEST(Qos, UdpIsWhitelistedWithUnicastPeers) {
  TransportSpec spec;
  spec.kind = TransportKind::kUdp;
  const auto q = participant_qos(spec, "t");
  EXPECT_FALSE(q.transport().use_builtin_transports);
  ASSERT_EQ(q.transport().user_transports.size(), 1u);
  const auto udp =
      std::dynamic_pointer_cast<frtps::UDPv4TransportDescriptor>(q.transport().user_transports[0]);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  EXPECT_EQ(q.wire_protocol().builtin.initialPeersList.size(), 1u);
}

TEST(Qos, DiscoveryServerClient) {
  TransportSpec spec;
  spec.kind = TransportKind::kDiscoveryServer;
  spec.server_port = 12345;
  const auto q = participant_qos(spec, "t");
  const auto& discovery = q.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1u);
  EXPECT_EQ(discovery.m_DiscoveryServers.front().metatrafficUnicastLocatorList.begin()->port, 12345u);
  spec.server_guid_prefix = "not a prefix";
  EXPECT_THROW(participant_qos(spec, "t"), std::invalid_argument);
}

TEST(Qos, ReplayTopicsAreReliableKeepAllWithShortHeartbeat) {
  const auto config = server::load_config(std::string(MOCAP_CONFIG_DIR) + "/broad_replay.yaml");
  const auto w = writer_qos(config.topics.imu);
  EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(w.resource_limits().max_samples_per_instance, 200);
  EXPECT_EQ(w.resource_limits().max_instances, 256);
  EXPECT_GE(w.resource_limits().max_samples,
            w.resource_limits().max_instances * w.resource_limits().max_samples_per_instance);
  EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod, eprosima::fastrtps::Duration_t(0, 2'000'000));
  const auto r = reader_qos(config.topics.status);
  EXPECT_EQ(r.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(r.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
}

TEST(Qos, LiveTopicsAreBestEffortKeepLast) {
  const auto config = server::load_config(std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml");
  const auto r = reader_qos(config.topics.imu);
  EXPECT_EQ(r.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(r.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(r.history().depth, 8);  // shallow: Fast DDS scans it per insertion
  EXPECT_GT(r.resource_limits().max_instances,
            static_cast<int32_t>(config.actors.front().skeleton.segments.size()));
}

// Hot standby: the outputs a pair duplicates are EXCLUSIVE with the writer's strength and an AUTOMATIC
// lease, on both sides (a SHARED reader would not match); status and the inputs stay SHARED.
TEST(Qos, StandbyOutputsAreExclusiveWithALeaseOnBothSides) {
  const auto config = server::load_config_text(R"(dds: { ownership_strength: 200, liveliness_lease_s: 0.1 }
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
)",
                                               "standby.yaml");
  for (const QosSpec* output : {&config.topics.segment, &config.topics.skeleton}) {
    const auto w = writer_qos(*output);
    EXPECT_EQ(w.ownership().kind, fdds::EXCLUSIVE_OWNERSHIP_QOS);
    EXPECT_EQ(w.ownership_strength().value, 200u);
    EXPECT_EQ(w.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
    EXPECT_EQ(w.liveliness().lease_duration, eprosima::fastrtps::Duration_t(0.1));
    EXPECT_LT(w.liveliness().announcement_period, w.liveliness().lease_duration);
    const auto r = reader_qos(*output);
    EXPECT_EQ(r.ownership().kind, fdds::EXCLUSIVE_OWNERSHIP_QOS);
    EXPECT_EQ(r.liveliness().lease_duration, eprosima::fastrtps::Duration_t(0.1));
  }
  for (const QosSpec* shared : {&config.topics.status, &config.topics.imu, &config.topics.command}) {
    EXPECT_EQ(writer_qos(*shared).ownership().kind, fdds::SHARED_OWNERSHIP_QOS);
    EXPECT_EQ(reader_qos(*shared).ownership().kind, fdds::SHARED_OWNERSHIP_QOS);
  }
  // Without the keys, nothing changes from before.
  const auto plain = server::load_config(std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml");
  EXPECT_EQ(reader_qos(plain.topics.segment).ownership().kind, fdds::SHARED_OWNERSHIP_QOS);
  EXPECT_EQ(writer_qos(plain.topics.segment).liveliness().lease_duration,
            fdds::LivelinessQosPolicy().lease_duration);
}

}  // namespace
}  // namespace mocap::dds
