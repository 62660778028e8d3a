// SPDX-License-Identifier: MIT
// The content filter of mocapd's mocap/imu_batch reader: it reads a batch's hub and every sample's sensor id
// from the serialized bytes, before the generated code cuts a string at an embedded NUL ("imu-01\0junk"
// would decode as imu-01) and takes a sequence longer than ImuBatch's bound (fastddsgen 2.3 checks
// neither). A batch that would not decode to what was sent (an id holding a NUL, more samples than the
// bound), whose hub is not a valid name (names.hpp), or that does not decode whole
// (mocap/dds/decodable_type.hpp) is refused whole and its samples are counted invalid in UnknownSensors.
// Ids that decode as sent pass whatever they are: mocapd judges each sample's id as mocap/imu's
// SensorFilter does, so one invalid or unknown id costs its batch no other sample.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "mocap/server/unknown_sensors.hpp"
#include "reader_filter.hpp"

namespace mocap::server {

/// What the bytes of a serialized ImuBatch say against its bounds and names.
struct BatchCheck {
  std::uint32_t samples = 1;           ///< the length of its sequence of samples; 1 when the bytes do not say
  std::string_view name;               ///< the hub or sensor id that is not a valid name, as its bytes are
  std::optional<std::string> problem;  ///< why the batch must be refused; nullopt when it need not
};

/// Checks the payload of a serialized ImuBatch (XCDR1): a malformed or short one, one whose hub is not a
/// valid name, one of more than BATCH_LENGTH samples and one with a sensor id holding a NUL have a problem.
[[nodiscard]] BatchCheck check_batch(const std::uint8_t* data, std::size_t length);

class BatchFilter final : public ReaderFilter {
 public:
  /// The class name under which the filter is registered on a participant.
  static constexpr const char* kClassName = "MOCAP_VALID_BATCHES";

  explicit BatchFilter(UnknownSensors& unknown) : unknown_(unknown) {}

  /// True for a batch without a problem that decodes whole; counts the others. Runs on Fast DDS's threads.
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& sample_info,
                const GUID_t& reader_guid) const override;

 private:
  UnknownSensors& unknown_;
};

}  // namespace mocap::server
