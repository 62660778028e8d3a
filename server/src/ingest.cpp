// SPDX-License-Identifier: MIT
#include "mocap/server/ingest.hpp"

#include <cmath>

#include "mocap/filters/stamp.hpp"

namespace mocap::server {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kAcceptedAfterGap:
      return "accepted_after_gap";
    case Verdict::kAcceptedAfterClockReset:
      return "accepted_after_clock_reset";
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

namespace {

/// How far after the last stamp given a sample whose own stamp is not past it is put.
constexpr std::int64_t kMinGivenStepNs = 1'000;
/// The weight of one in-line step in the sensor's average period.
constexpr std::int64_t kPeriodAverageOf = 16;

}  // namespace

Verdict IngestCheck::check(std::uint32_t seq, filters::ImuSample& sample, std::int64_t receive_ns) {
  // Sequence numbers only tell how many samples were lost; a reordered one is caught by its stamp.
  const std::uint32_t seq_step = seq - last_seq_;  // unsigned: wraps like the sensor's counter
  const bool next_in_sequence = have_seq_ && seq_step == 1;
  if (!have_seq_ || (seq_step >= 1 && seq_step < 0x80000000U)) {
    if (have_seq_) counters_.sequence_gaps += seq_step - 1;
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
  const std::int64_t dt_max_ns = dt_max_ns_;
  Verdict verdict = Verdict::kAccepted;
  const std::int64_t own_stamp_ns = sample.stamp_ns;
  bool repeated_stamp = false;
  if (have_stamp_) {
    const std::int64_t step = filters::stamp_difference(sample.stamp_ns, last_stamp_ns_);
    repeated_stamp = step == 0 && next_in_sequence && period_ns_ > 0;
    const std::int64_t silence = filters::stamp_difference(receive_ns, last_receive_ns_);
    const bool in_line = step > 0 && step <= dt_max_ns;
    // A sensor that stopped and came back: its stamps jumped about as far as it was silent.
    const bool after_silence = step > dt_max_ns && silence >= filters::stamp_difference(step, dt_max_ns);
    if (after_silence) {
      verdict = Verdict::kAcceptedAfterGap;
    } else if (!in_line && !repeated_stamp) {
      const std::int64_t run_step = filters::stamp_difference(sample.stamp_ns, run_stamp_ns_);
      run_length_ = run_length_ > 0 && run_step > 0 && run_step <= dt_max_ns ? run_length_ + 1 : 1;
      run_stamp_ns_ = sample.stamp_ns;
      if (run_length_ < kResyncRun) {
        return reject(Verdict::kRejectedStampOrder, counters_.rejected_stamp_order,
                      "stamp " + std::to_string(sample.stamp_ns) + " out of line with " +
                          std::to_string(last_stamp_ns_) + " (a clock jump is taken after " +
                          std::to_string(kResyncRun) + " consistent samples)");
      }
      verdict = Verdict::kAcceptedAfterClockReset;
    }
  }
  run_length_ = 0;
  // A field whose length overflows a double (finite components near 1e308) is as unusable as a NaN one.
  const bool some_mag = sample.mag_S.array().isFinite().any();
  if (some_mag && !(sample.mag_S.allFinite() && std::isfinite(sample.mag_S.squaredNorm()))) {
    ++counters_.mag_dropped;
    sample.mag_S.setConstant(std::nan(""));
  }
  if (have_stamp_ && !restarts_filter(verdict)) {
    if (repeated_stamp) {
      sample.stamp_ns = given_stamp_ns_ + period_ns_;
      ++counters_.restamped;
    } else {
      // The step from the stamp given last: after a repeated stamp the sensor's own step spans two samples.
      const std::int64_t given_step = filters::stamp_difference(own_stamp_ns, given_stamp_ns_);
      if (given_step < kMinGivenStepNs) {
        sample.stamp_ns = given_stamp_ns_ + kMinGivenStepNs;
      } else {
        period_ns_ = period_ns_ == 0 ? given_step : period_ns_ + (given_step - period_ns_) / kPeriodAverageOf;
      }
    }
  }
  have_stamp_ = true;
  last_stamp_ns_ = own_stamp_ns;
  given_stamp_ns_ = sample.stamp_ns;
  last_receive_ns_ = receive_ns;
  ++counters_.accepted;
  if (verdict == Verdict::kAcceptedAfterGap) ++counters_.gap_resets;
  if (verdict == Verdict::kAcceptedAfterClockReset) {
    ++counters_.clock_resets;
    last_seq_ = seq;  // a rebooted sensor counts from 0 again
  }
  return verdict;
}

}  // namespace mocap::server
