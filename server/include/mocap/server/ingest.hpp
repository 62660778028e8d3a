// SPDX-License-Identifier: MIT
// Per-sensor checks between the wire and the filter: the filter never sees a sample refused here. A clock
// fault never locks a sensor out: an isolated stamp out of line is refused, a run of consistent ones on a new
// timeline (a reboot, a clock step) is taken as the sensor's clock after kResyncRun samples. A new sample
// that repeats its predecessor's stamp (real loggers stamp about 1 % of samples so, two read in one go) is a
// measurement like any other: dropping it would lose its part of the motion, so it is given a stamp one
// period after its predecessor's.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

enum class Verdict {
  kAccepted,
  kAcceptedAfterGap,         ///< the sensor was silent longer than dt_max_s: restart the filter first
  kAcceptedAfterClockReset,  ///< the sensor's clock jumped and a run confirmed it: restart the filter first
  kRejectedNonFinite,        ///< NaN or inf in gyro or accel (NaN in mag only means "no magnetometer")
  kRejectedOutOfRange,       ///< |gyro| or |accel| component above the configured limit
  kRejectedStampOrder,       ///< stamp out of line with the sensor's clock (duplicate, reordered, a jump)
};

/// Consistent samples on a new timeline that re-synchronise a sensor whose clock jumped.
inline constexpr int kResyncRun = 5;

[[nodiscard]] inline bool accepted(Verdict v) {
  return v == Verdict::kAccepted || v == Verdict::kAcceptedAfterGap || v == Verdict::kAcceptedAfterClockReset;
}
/// An accepted sample after which the filter starts again.
[[nodiscard]] inline bool restarts_filter(Verdict v) {
  return v == Verdict::kAcceptedAfterGap || v == Verdict::kAcceptedAfterClockReset;
}
const char* to_string(Verdict v);

struct IngestCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_out_of_range = 0;
  std::uint64_t rejected_stamp_order = 0;
  std::uint64_t sequence_gaps = 0;  ///< samples missing by sequence number (lost on the way)
  std::uint64_t gap_resets = 0;     ///< filter restarts after a stamp gap
  std::uint64_t clock_resets = 0;   ///< re-synchronisations after a clock jump
  std::uint64_t mag_dropped = 0;    ///< magnetometer partly non-finite, or its length: used as absent
  std::uint64_t restamped = 0;      ///< new samples with their predecessor's stamp, given one a period on
  [[nodiscard]] std::uint64_t rejected() const {
    return rejected_non_finite + rejected_out_of_range + rejected_stamp_order;
  }
};

/// The checks of one sensor; keeps the state of its previous accepted sample.
class IngestCheck {
 public:
  explicit IngestCheck(const IngestConfig& config)
      : config_(config), dt_max_ns_(static_cast<std::int64_t>(std::llround(config.dt_max_s * 1e9))) {}

  /// Judges one sample, received at `receive_ns` (the host's steady clock), and counts the verdict. May
  /// clean `sample`: a magnetometer with some but not all components finite is made absent, since a
  /// partial field direction is meaningless.
  ///
  /// Stamps: a step in (0, dt_max_s] is accepted; a longer one too when the sensor was silent for about as
  /// long (a sensor that stopped and came back; the filter restarts). Anything else is out of line and
  /// refused, unless it is the kResyncRun-th of a run whose own steps are in (0, dt_max_s]: then the run's
  /// timeline becomes the sensor's (a clock reset; the filter restarts). A step of 0 with the next sequence
  /// number is a new sample with a repeated stamp: accepted, its stamp set to the last one given plus the
  /// sensor's period (the average in-line step); a repeat of the same sequence number is a duplicate and
  /// refused. Stamps given stay increasing: a sample whose own stamp is not past the last one given (a
  /// repeated stamp's period overshot) gets 1 µs after it.
  Verdict check(std::uint32_t seq, filters::ImuSample& sample, std::int64_t receive_ns);

  /// New limits (a configuration reload); the sensor's timeline and counters stay.
  void set_config(const IngestConfig& config) {
    config_ = config;
    dt_max_ns_ = static_cast<std::int64_t>(std::llround(config.dt_max_s * 1e9));
  }

  [[nodiscard]] const IngestCounters& counters() const { return counters_; }
  /// What the last rejected sample had wrong, for ServerStatus; empty until one is rejected.
  [[nodiscard]] const std::string& last_error() const { return last_error_; }

 private:
  Verdict reject(Verdict v, std::uint64_t& counter, std::string message);

  IngestConfig config_;
  std::int64_t dt_max_ns_;
  IngestCounters counters_;
  std::string last_error_;
  bool have_stamp_ = false;
  std::int64_t last_stamp_ns_ = 0;    ///< of the last accepted sample, as the sensor stamped it
  std::int64_t given_stamp_ns_ = 0;   ///< and as it went on to the filter
  std::int64_t period_ns_ = 0;        ///< the sensor's step, averaged over in-line samples; 0: none yet
  std::int64_t last_receive_ns_ = 0;  ///< when it arrived
  int run_length_ = 0;                ///< consistent out-of-line samples in a row
  std::int64_t run_stamp_ns_ = 0;     ///< the last of them
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
};

}  // namespace mocap::server
