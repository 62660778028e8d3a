// SPDX-License-Identifier: MIT
// The content filter of mocapd's mocap/imu reader: it passes samples of configured sensors only. It runs in
// Fast DDS's receive path before a sample enters the reader's history, so unknown ids never take one of the
// reader's instance slots (a flood of them cannot lock out a sensor that starts later) and ids that are
// not valid names (too long, not UTF-8, control characters) never reach any code that might choke on
// them. Samples of configured sensors that do not decode whole (a truncated payload, whose other fields
// would be an older sample's) are dropped too (mocap/dds/decodable_type.hpp). What it drops is counted in
// UnknownSensors.
#pragma once

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/server/unknown_sensors.hpp"
#include "reader_filter.hpp"

namespace mocap::server {

/// The sensor id at the front of a serialized ImuSample (its first member), or nullopt when the payload
/// is too short or malformed for one.
[[nodiscard]] std::optional<std::string_view> sensor_id_of(const std::uint8_t* data, std::size_t length);

/// Counts a sample of `id`, which no actor has, in `unknown`: as an unknown sensor if `id` is a valid name,
/// as an invalid sample otherwise. The filter's count, and mocapd's for the samples of an ImuBatch, whose
/// filter (BatchFilter) passes any valid id.
void record_unconfigured(UnknownSensors& unknown, std::string_view id);

class SensorFilter final : public ReaderFilter {
 public:
  /// The class name under which the filter is registered on a participant.
  static constexpr const char* kClassName = "MOCAP_CONFIGURED_SENSORS";

  SensorFilter(const std::vector<std::string>& sensor_ids, UnknownSensors& unknown);

  /// True for a sample of a configured sensor; counts the others. Runs on Fast DDS's threads.
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& sample_info,
                const GUID_t& reader_guid) const override;

 private:
  std::set<std::string, std::less<>> sensor_ids_;
  UnknownSensors& unknown_;
};

}  // namespace mocap::server
