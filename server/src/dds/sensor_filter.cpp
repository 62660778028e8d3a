// SPDX-License-Identifier: MIT
#include "sensor_filter.hpp"

#include "Common.h"
#include "cdr_cursor.hpp"
#include "mocap/text/names.hpp"

namespace mocap::server {

std::optional<std::string_view> sensor_id_of(const std::uint8_t* data, std::size_t length) {
  // The string is the sample's first member: its 4-byte length (counting the terminating NUL), then its
  // bytes.
  CdrCursor cdr(data, length);
  if (!cdr.header()) return std::nullopt;
  return cdr.string();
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
