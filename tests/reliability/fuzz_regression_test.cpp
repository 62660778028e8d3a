// SPDX-License-Identifier: MIT
// Inputs the libFuzzer targets found (tests/fuzz/README.md, "Found so far"), kept as unit tests so that
// every build replays them, not only scripts/fuzz.sh.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "ImuSamplePubSubTypes.h"
#include "dds/sensor_filter.hpp"
#include "fastcdr/exceptions/BadParamException.h"

namespace mocap::test {
namespace {

std::vector<std::uint8_t> seed(const std::string& name) {
  std::ifstream in(std::filesystem::path(MOCAP_FUZZ_CORPUS_DIR) / "imu_sample" / name, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Found by imu_sample_fuzz: a payload whose encapsulation is not XCDR1 (first byte 0xe0). fastddsgen
// 2.3's deserialize() catches only NotEnoughMemoryException and lets Fast CDR's BadParamException out, in
// whichever thread takes the sample. mocapd's content filter runs first and must refuse it.
TEST(FuzzRegression, ForeignEncapsulationIsRefusedByTheContentFilterBeforeTheTypeSupport) {
  auto bytes = seed("regression_foreign_encapsulation.bin");
  ASSERT_EQ(bytes.size(), 50u);
  EXPECT_FALSE(server::sensor_id_of(bytes.data(), bytes.size()));

  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  mocap::ImuSamplePubSubType type;
  mocap::ImuSample sample;
  EXPECT_THROW(type.deserialize(&payload, &sample), eprosima::fastcdr::exception::BadParamException)
      << "the type support no longer throws: the filter's check is then a second line, not the only one";
}

}  // namespace
}  // namespace mocap::test
