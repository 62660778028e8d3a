// SPDX-License-Identifier: MIT
#include "batch_filter.hpp"

#include "Common.h"
#include "ImuSample.h"
#include "cdr_cursor.hpp"
#include "mocap/text/names.hpp"

namespace mocap::server {

namespace {

/// An ImuSample after its sensor id: seq, stamp_ns and three Vector3.
bool skip_sample_fields(CdrCursor& cdr) { return cdr.skip(4, 4) && cdr.skip(8, 8) && cdr.skip(8, 9 * 8); }

}  // namespace

BatchCheck check_batch(const std::uint8_t* data, std::size_t length) {
  BatchCheck check;
  CdrCursor cdr(data, length);
  std::optional<std::string_view> hub;
  std::optional<std::uint32_t> samples;
  if (!cdr.header() || !(hub = cdr.string()) || !cdr.skip(4, 4) || !(samples = cdr.u32())) {
    check.problem = "malformed ImuBatch";
    return check;
  }
  check.samples = *samples;
  if (const auto problem = text::name_problem(*hub, mocap::NAME_LENGTH)) {
    check.name = *hub;
    check.problem = "hub: " + *problem;
    return check;
  }
  if (*samples > mocap::BATCH_LENGTH) {
    check.problem = std::to_string(*samples) + " samples, over ImuBatch's bound of " +
                    std::to_string(mocap::BATCH_LENGTH);
    return check;
  }
  for (std::uint32_t i = 0; i < *samples; ++i) {
    const auto id = cdr.string();
    if (!id || !skip_sample_fields(cdr)) {
      check.problem = "malformed ImuBatch: sample " + std::to_string(i) + " is cut";
      return check;
    }
    if (const auto nul = id->find('\0'); nul != std::string_view::npos) {
      check.name = *id;
      check.problem = "sample " + std::to_string(i) + "'s sensor id holds a NUL at byte " +
                      std::to_string(nul) + ", where the generated code would cut it";
      return check;
    }
  }
  return check;
}

bool BatchFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                           const GUID_t& /*reader_guid*/) const {
  const BatchCheck check = check_batch(payload.data, payload.length);
  if (check.problem) {
    unknown_.record_invalid_batch(check.name, *check.problem, check.samples);
    return false;
  }
  if (decodes(payload)) return true;
  unknown_.record_invalid_batch({}, "does not decode (truncated or not XCDR1)", check.samples);
  return false;
}

}  // namespace mocap::server
