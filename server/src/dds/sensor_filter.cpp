// SPDX-License-Identifier: MIT
#include "sensor_filter.hpp"

#include <cstring>

#include "Common.h"
#include "mocap/text/names.hpp"

namespace mocap::server {

std::optional<std::string_view> sensor_id_of(const std::uint8_t* data, std::size_t length) {
  // 4 bytes of encapsulation (XCDR1: 0x0000 big endian, 0x0001 little endian, then options), then the
  // string: a 4-byte length that counts its terminating NUL, and the characters.
  constexpr std::size_t kHeader = 8;
  if (data == nullptr || length < kHeader + 1 || data[0] != 0 || data[1] > 1) return std::nullopt;
  std::uint32_t size = 0;
  std::memcpy(&size, data + 4, sizeof size);
  if (data[1] == 0) size = __builtin_bswap32(size);
  if (size == 0 || size > length - kHeader || data[kHeader + size - 1] != 0) return std::nullopt;
  return std::string_view(reinterpret_cast<const char*>(data + kHeader), size - 1);
}

void record_unconfigured(UnknownSensors& unknown, std::string_view id) {
  if (const auto problem = text::name_problem(id, mocap::NAME_LENGTH)) {
    unknown.record_invalid(id, *problem);
  } else {
    unknown.record(id);
  }
}

SensorFilter::SensorFilter(const std::vector<std::string>& sensor_ids, UnknownSensors& unknown)
    : sensor_ids_(sensor_ids.begin(), sensor_ids.end()), unknown_(unknown) {}

bool SensorFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                            const GUID_t& /*reader_guid*/) const {
  const auto id = sensor_id_of(payload.data, payload.length);
  if (!id) {
    unknown_.record_invalid({}, "malformed sample");
    return false;
  }
  if (sensor_ids_.contains(*id)) {
    if (decodes(payload)) return true;
    unknown_.record_invalid(*id, "does not decode (truncated or not XCDR1)");
    return false;
  }
  record_unconfigured(unknown_, *id);
  return false;
}

}  // namespace mocap::server
