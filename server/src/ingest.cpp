// SPDX-License-Identifier: MIT
#include "mocap/server/ingest.hpp"

#include <cmath>

namespace mocap::server {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kAcceptedAfterGap:
      return "accepted_after_gap";
    case Verdict::kRejectedNonFinite:
      return "non_finite";
    case Verdict::kRejectedOutOfRange:
      return "out_of_range";
    case Verdict::kRejectedStampOrder:
      return "stamp_order";
  }
  return "?";
}

Verdict IngestCheck::reject(Verdict v, std::uint64_t& counter, std::string message) {
  ++counter;
  last_error_ = std::move(message);
  return v;
}

Verdict IngestCheck::check(std::uint32_t seq, filters::ImuSample& sample) {
  // Sequence numbers only tell how many samples were lost; a reordered one is caught by its stamp.
  const std::uint32_t step = seq - last_seq_;  // unsigned: wraps like the sensor's counter
  if (!have_seq_ || (step >= 1 && step < 0x80000000U)) {
    if (have_seq_) counters_.sequence_gaps += step - 1;
    have_seq_ = true;
    last_seq_ = seq;
  }
  if (!sample.gyr_S.allFinite() || !sample.acc_S.allFinite()) {
    return reject(Verdict::kRejectedNonFinite, counters_.rejected_non_finite,
                  "non-finite gyro or accel at stamp " + std::to_string(sample.stamp_ns));
  }
  if (sample.gyr_S.cwiseAbs().maxCoeff() > config_.gyro_max ||
      sample.acc_S.cwiseAbs().maxCoeff() > config_.accel_max) {
    return reject(Verdict::kRejectedOutOfRange, counters_.rejected_out_of_range,
                  "gyro or accel out of range at stamp " + std::to_string(sample.stamp_ns));
  }
  if (have_stamp_ && sample.stamp_ns <= last_stamp_ns_) {
    return reject(
        Verdict::kRejectedStampOrder, counters_.rejected_stamp_order,
        "stamp " + std::to_string(sample.stamp_ns) + " not after " + std::to_string(last_stamp_ns_));
  }
  const bool some_mag = sample.mag_S.array().isFinite().any();
  if (some_mag && !sample.mag_S.allFinite()) {
    ++counters_.mag_dropped;
    sample.mag_S.setConstant(std::nan(""));
  }
  const bool gap =
      have_stamp_ && static_cast<double>(sample.stamp_ns - last_stamp_ns_) * 1e-9 > config_.dt_max_s;
  have_stamp_ = true;
  last_stamp_ns_ = sample.stamp_ns;
  ++counters_.accepted;
  if (gap) {
    ++counters_.gap_resets;
    return Verdict::kAcceptedAfterGap;
  }
  return Verdict::kAccepted;
}

}  // namespace mocap::server
