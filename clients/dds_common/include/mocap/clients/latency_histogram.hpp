// SPDX-License-Identifier: MIT
// Latency percentiles in fixed memory: 1 µs buckets up to a ceiling, so a run of any length and rate
// (170k samples/s for minutes) costs the same few MB and no allocation per sample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mocap::clients {

/// Latencies of one run, in microseconds.
struct LatencyStats {
  std::size_t sent = 0;
  std::size_t received = 0;  ///< samples whose reply arrived (best effort may drop some)
  double p50_us = 0.0;
  double p90_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

class LatencyHistogram {
 public:
  /// Latencies at or above `ceiling_us` share the last bucket (the exact maximum is still kept).
  explicit LatencyHistogram(std::size_t ceiling_us = 2'000'000) : buckets_(ceiling_us + 1, 0) {}

  void add(double latency_us) {
    const auto bucket = latency_us <= 0.0 ? std::size_t{0} : static_cast<std::size_t>(latency_us);
    ++buckets_[bucket < buckets_.size() ? bucket : buckets_.size() - 1];
    ++count_;
    if (latency_us > max_us_) max_us_ = latency_us;
  }
  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] double max_us() const { return max_us_; }
  /// The smallest bucket (µs, its lower edge) below which a fraction `q` of the samples lie; 0 if empty.
  [[nodiscard]] double quantile_us(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < buckets_.size(); ++i) {
      seen += buckets_[i];
      if (seen > rank) return static_cast<double>(i);
    }
    return max_us_;
  }
  /// p50/p90/p99/max of what was added; `sent` is the caller's.
  [[nodiscard]] LatencyStats stats(std::size_t sent) const {
    return {.sent = sent,
            .received = static_cast<std::size_t>(count_),
            .p50_us = quantile_us(0.5),
            .p90_us = quantile_us(0.9),
            .p99_us = quantile_us(0.99),
            .max_us = max_us_};
  }

 private:
  std::vector<std::uint32_t> buckets_;
  std::uint64_t count_ = 0;
  double max_us_ = 0.0;
};

}  // namespace mocap::clients
