// SPDX-License-Identifier: MIT
// The Command wire type (mocap/command) survives CDR serialisation and is keyed by the daemon it addresses.
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "CommandPubSubTypes.h"

namespace mocap::test {
namespace {

mocap::Command make_command(const std::string& server, std::uint32_t id) {
  mocap::Command c;
  c.server(server);
  c.id(id);
  c.kind(mocap::COMMAND_CALIBRATE_POSE);
  c.argument("n_pose");
  return c;
}

TEST(CommandType, RoundTripsThroughCdr) {
  mocap::CommandPubSubType type;
  mocap::Command sent = make_command("mocapd", 42);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sent)());
  ASSERT_TRUE(type.serialize(&sent, &payload));
  mocap::Command received;
  ASSERT_TRUE(type.deserialize(&payload, &received));
  EXPECT_EQ(received.server(), "mocapd");
  EXPECT_EQ(received.id(), 42u);
  EXPECT_EQ(received.kind(), mocap::COMMAND_CALIBRATE_POSE);
  EXPECT_EQ(received.argument(), "n_pose");
}

TEST(CommandType, KeyIsTheAddressedServerOnly) {
  mocap::CommandPubSubType type;
  ASSERT_TRUE(type.m_isGetKeyDefined);
  mocap::Command a = make_command("mocapd", 1);
  mocap::Command b = make_command("mocapd", 2);
  mocap::Command other = make_command("mocapd-2", 1);
  eprosima::fastrtps::rtps::InstanceHandle_t ka, kb, ko;
  ASSERT_TRUE(type.getKey(&a, &ka));
  ASSERT_TRUE(type.getKey(&b, &kb));
  ASSERT_TRUE(type.getKey(&other, &ko));
  EXPECT_EQ(ka, kb);
  EXPECT_NE(ka, ko);
}

}  // namespace
}  // namespace mocap::test
