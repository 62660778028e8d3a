// SPDX-License-Identifier: MIT
// check_batch reads a serialized ImuBatch's hub and sensor ids as their bytes are and its length against the
// bound: what the generated deserializer would take other than it was sent (an id cut at a NUL, 300 samples
// of a sequence of 256) is a problem.
#include "dds/batch_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "ImuSamplePubSubTypes.h"

namespace mocap::server {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

mocap::ImuBatch batch_of(const std::string& hub, const std::vector<std::string>& ids) {
  mocap::ImuBatch batch;
  batch.hub(hub);
  for (const auto& id : ids) {
    mocap::ImuSample s;
    s.sensor_id(id);
    s.seq(static_cast<std::uint32_t>(batch.samples().size()));
    batch.samples().push_back(s);
  }
  return batch;
}

std::vector<std::uint8_t> serialized(mocap::ImuBatch batch) {
  mocap::ImuBatchPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&batch)());
  EXPECT_TRUE(type.serialize(&batch, &payload));
  return {payload.data, payload.data + payload.length};
}

BatchCheck check(const std::vector<std::uint8_t>& bytes) { return check_batch(bytes.data(), bytes.size()); }

TEST(CheckBatch, AWellFormedBatchHasNoProblem) {
  const auto c = check(serialized(batch_of("hub-1", {"imu-01", "a-longer-sensor-id", "x"})));
  EXPECT_EQ(c.problem, std::nullopt);
  EXPECT_EQ(c.samples, 3u);
  EXPECT_EQ(check(serialized(batch_of("hub-1", {}))).problem, std::nullopt);
  EXPECT_EQ(check(serialized(batch_of("hub-1", std::vector<std::string>(256, "imu-01")))).problem,
            std::nullopt);
}

TEST(CheckBatch, AnIdWithANulIsReadWholeAndRefused) {
  auto bytes = serialized(batch_of("hub-1", {"imu-02", "imu-01#junk", "imu-03"}));
  const std::string marked = "imu-01#junk";
  auto at = std::search(bytes.begin(), bytes.end(), marked.begin(), marked.end());
  ASSERT_NE(at, bytes.end());
  at[6] = 0;
  const auto c = check(bytes);
  ASSERT_TRUE(c.problem.has_value());
  EXPECT_EQ(*c.problem, "sample 1's sensor id holds a NUL at byte 6, where the generated code would cut it");
  EXPECT_EQ(c.name, std::string_view("imu-01\0junk", 11));
  EXPECT_EQ(c.samples, 3u);
}

TEST(CheckBatch, MoreSamplesThanTheBoundAreAProblem) {
  const auto c = check(serialized(batch_of("hub-1", std::vector<std::string>(257, "imu-01"))));
  ASSERT_TRUE(c.problem.has_value());
  EXPECT_EQ(*c.problem, "257 samples, over ImuBatch's bound of 256");
  EXPECT_EQ(c.samples, 257u);
}

TEST(CheckBatch, AHubThatIsNotAValidNameIsAProblem) {
  const auto bytes = serialized(batch_of("hub\x01", {"imu-01"}));  // c.name is a view of them
  const auto c = check(bytes);
  ASSERT_TRUE(c.problem.has_value());
  EXPECT_EQ(*c.problem, "hub: control character");
  EXPECT_EQ(c.name, "hub\x01");
}

TEST(CheckBatch, EveryCutOfABatchIsMalformed) {
  const auto bytes = serialized(batch_of("hub-1", {"imu-01", "imu-02"}));
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    const auto c = check_batch(bytes.data(), length);
    ASSERT_TRUE(c.problem.has_value()) << "cut at " << length;
    EXPECT_TRUE(c.problem->starts_with("malformed ImuBatch")) << *c.problem;
  }
  EXPECT_EQ(check_batch(nullptr, 0).problem, "malformed ImuBatch");
}

TEST(CheckBatch, BigEndianIsReadToo) {
  auto bytes = serialized(batch_of("hub-1", {"imu-01"}));
  ASSERT_EQ(bytes[1], 1);  // little endian on this machine: turn every 4-byte length and the seq around
  bytes[1] = 0;
  const auto swap4 = [&](std::size_t at) { std::reverse(bytes.begin() + at, bytes.begin() + at + 4); };
  swap4(4);   // the hub's length: "hub-1\0" → 6, then 2 bytes of padding
  swap4(16);  // the batch's seq
  swap4(20);  // the number of samples
  swap4(24);  // the sensor id's length
  const auto c = check(bytes);
  EXPECT_EQ(c.problem, std::nullopt);
  EXPECT_EQ(c.samples, 1u);
}

}  // namespace
}  // namespace mocap::server
