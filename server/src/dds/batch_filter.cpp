// SPDX-License-Identifier: MIT
#include "batch_filter.hpp"

#include <cstring>

#include "Common.h"
#include "ImuSample.h"
#include "mocap/text/names.hpp"

namespace mocap::server {

namespace {

/// Reads XCDR1 from a payload: alignment counts from the end of the 4-byte encapsulation header.
class CdrCursor {
 public:
  CdrCursor(const std::uint8_t* data, std::size_t length) : data_(data), length_(length) {}

  /// The encapsulation is XCDR1 (0x0000 big endian, 0x0001 little endian).
  [[nodiscard]] bool header() {
    if (data_ == nullptr || length_ < kHeader || data_[0] != 0 || data_[1] > 1) return false;
    big_endian_ = data_[1] == 0;
    at_ = kHeader;
    return true;
  }
  [[nodiscard]] std::optional<std::uint32_t> u32() {
    if (!skip_to(4, 4)) return std::nullopt;
    std::uint32_t v = 0;
    std::memcpy(&v, data_ + at_, sizeof v);
    at_ += 4;
    return big_endian_ ? __builtin_bswap32(v) : v;
  }
  /// A string's characters, every byte but the terminating NUL.
  [[nodiscard]] std::optional<std::string_view> string() {
    const auto size = u32();
    if (!size || *size == 0 || *size > length_ - at_ || data_[at_ + *size - 1] != 0) return std::nullopt;
    const std::string_view text(reinterpret_cast<const char*>(data_ + at_), *size - 1);
    at_ += *size;
    return text;
  }
  /// Steps over `bytes` aligned to `alignment`.
  [[nodiscard]] bool skip(std::size_t alignment, std::size_t bytes) {
    if (!skip_to(alignment, bytes)) return false;
    at_ += bytes;
    return true;
  }

 private:
  static constexpr std::size_t kHeader = 4;
  /// Aligns to `alignment` with `bytes` left after it.
  [[nodiscard]] bool skip_to(std::size_t alignment, std::size_t bytes) {
    const std::size_t aligned = kHeader + (at_ - kHeader + alignment - 1) / alignment * alignment;
    if (aligned > length_ || length_ - aligned < bytes) return false;
    at_ = aligned;
    return true;
  }

  const std::uint8_t* data_;
  std::size_t length_;
  std::size_t at_ = 0;
  bool big_endian_ = false;
};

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
