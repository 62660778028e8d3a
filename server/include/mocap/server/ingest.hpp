// SPDX-License-Identifier: MIT
// Per-sensor checks between the wire and the filter: the filter never sees a sample refused here.
#pragma once

#include <cstdint>
#include <string>

#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

enum class Verdict {
  kAccepted,
  kAcceptedAfterGap,    ///< accepted, but the stamp gap exceeds dt_max_s: restart the filter first
  kRejectedNonFinite,   ///< NaN or inf in gyro or accel (NaN in mag only means "no magnetometer")
  kRejectedOutOfRange,  ///< |gyro| or |accel| component above the configured limit
  kRejectedStampOrder,  ///< stamp not after the previous accepted one (duplicate or reordered)
};

[[nodiscard]] inline bool accepted(Verdict v) {
  return v == Verdict::kAccepted || v == Verdict::kAcceptedAfterGap;
}
const char* to_string(Verdict v);

struct IngestCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_out_of_range = 0;
  std::uint64_t rejected_stamp_order = 0;
  std::uint64_t sequence_gaps = 0;  ///< samples missing by sequence number (lost on the way)
  std::uint64_t gap_resets = 0;     ///< filter restarts after a stamp gap
  std::uint64_t mag_dropped = 0;    ///< magnetometer partly non-finite: used as absent
  [[nodiscard]] std::uint64_t rejected() const {
    return rejected_non_finite + rejected_out_of_range + rejected_stamp_order;
  }
};

/// The checks of one sensor; keeps the state of its previous accepted sample.
class IngestCheck {
 public:
  explicit IngestCheck(const IngestConfig& config) : config_(config) {}

  /// Judges one sample and counts the verdict. May clean `sample`: a magnetometer with some but not
  /// all components finite is made absent, since a partial field direction is meaningless.
  Verdict check(std::uint32_t seq, filters::ImuSample& sample);

  [[nodiscard]] const IngestCounters& counters() const { return counters_; }
  /// What the last rejected sample had wrong, for ServerStatus; empty until one is rejected.
  [[nodiscard]] const std::string& last_error() const { return last_error_; }

 private:
  Verdict reject(Verdict v, std::uint64_t& counter, std::string message);

  IngestConfig config_;
  IngestCounters counters_;
  std::string last_error_;
  bool have_stamp_ = false;
  std::int64_t last_stamp_ns_ = 0;
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
};

}  // namespace mocap::server
