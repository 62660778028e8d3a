// SPDX-License-Identifier: MIT
// A reader of serialized XCDR1 payloads for mocapd's content filters, which look at fields before the
// generated code does (it cuts strings at a NUL and takes sequences beyond their bounds).
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>

namespace mocap::server {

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

}  // namespace mocap::server
