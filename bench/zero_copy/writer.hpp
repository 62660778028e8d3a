// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy's writer (the measuring process): A hubs × 17 samples per tick, either variant.
#pragma once

#include <chrono>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <string>
#include <vector>

#include "ImuSample.h"
#include "plain_batch.hpp"

namespace mocap::bench::zero_copy {

struct WriterResult {
  std::uint64_t sent = 0;  ///< samples written in the measured window
  std::uint64_t write_failures = 0;
  std::uint64_t loan_failures = 0;
  double cpu_s = 0.0;  ///< this process over the measured window
  double lag_p99_us = 0.0;
  bool loaned_in_shared_pool = false;  ///< plain: the first loan lay in a data-sharing segment
  std::string segment;
};

/// The writing process's side of one pass: its participant, the variant's writer and the batches it fills.
class Writer {
 public:
  Writer(const Load& load, Variant variant);

  bool wait_matched(std::chrono::milliseconds timeout);

  /// Writes warm-up and measured ticks; a stop signal ends it early.
  WriterResult run();

 private:
  bool write_keyed(std::size_t a, std::int64_t k, double t_s);
  bool write_plain(std::uint32_t hub, std::int64_t k, double t_s, WriterResult& r);

  Load load_;
  Variant variant_;
  mocap::dds::Participant participant_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::vector<mocap::ImuBatch> batches_;  ///< keyed: one per hub, built once, only numbers change
  PlainImuBatch plain_;                   ///< plain: the batch being built before its copy into a loan
};

}  // namespace mocap::bench::zero_copy
