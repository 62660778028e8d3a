// SPDX-License-Identifier: MIT
#include "writer.hpp"

#include <sys/prctl.h>

#include <cmath>
#include <cstring>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <thread>

#include "ImuSamplePubSubTypes.h"
#include "bench_config.hpp"
#include "mocap/bench/bench_stats.hpp"
#include "mocap/bench/turning_sensor.hpp"
#include "mocap/clients/latency_histogram.hpp"
#include "mocap/dds/qos.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/stop_signals.hpp"
#include "turning_sample.hpp"

namespace mocap::bench::zero_copy {

namespace fdds = eprosima::fastdds::dds;
namespace program = mocap::program;
namespace loadbench = mocap::clients::loadbench;

Writer::Writer(const Load& load, Variant variant)
    : load_(load), variant_(variant), participant_(load.domain, {}, "mocap-bench-zero-copy") {
  const auto spec = batch_qos(load, variant);
  if (variant == Variant::kKeyed) {
    writer_ = participant_.make_writer<mocap::ImuBatchPubSubType>(mocap::dds::kImuBatchTopic, spec);
    batches_.resize(static_cast<std::size_t>(load.actors));
    const loadbench::Volume volume{load.actors, kSensors};
    for (std::size_t a = 0; a < batches_.size(); ++a) {
      batches_[a].hub(loadbench::actor_name(a));
      batches_[a].samples().resize(kSensors);
      for (std::size_t j = 0; j < kSensors; ++j)
        batches_[a].samples()[j].sensor_id(loadbench::sensor_id(volume, a * kSensors + j));
    }
    return;
  }
  auto* topic = plain_topic(participant_);
  auto* publisher = participant_.get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (publisher == nullptr) throw mocap::dds::DdsError("cannot create a publisher");
  auto qos = mocap::dds::writer_qos(spec);
  share_data(qos);
  writer_ = publisher->create_datawriter(topic, qos);
  if (writer_ == nullptr) {
    throw mocap::dds::DdsError(std::string("cannot create a data-sharing writer on ") + kPlainTopic +
                               " (Fast DDS's error above says why)");
  }
}

bool Writer::wait_matched(std::chrono::milliseconds timeout) {
  return mocap::dds::wait_for_readers(*writer_, 1, timeout);
}

WriterResult Writer::run() {
  // The default 50 µs timer slack would make every sleep_until that late.
  prctl(PR_SET_TIMERSLACK, 1UL);
  WriterResult r;
  mocap::clients::LatencyHistogram lag;
  const auto period = std::chrono::nanoseconds(std::llround(1e9 / load_.rate_hz));
  const auto hub_offset = period / load_.actors;  // hubs are not synchronised: spread them
  const std::int64_t warm = load_.warm_ticks();
  const std::int64_t end = warm + load_.measured_ticks();
  double cpu_start = 0.0;
  const auto t0 = Clock::now() + std::chrono::milliseconds(10);
  for (std::int64_t k = 0; k < end && !program::stop_requested(); ++k) {
    if (k == warm) cpu_start = bench::own_cpu_seconds();
    const double t_s = static_cast<double>(k) / load_.rate_hz;
    for (int a = 0; a < load_.actors; ++a) {
      const auto due = t0 + k * period + a * hub_offset;
      std::this_thread::sleep_until(due);
      if (k >= warm) lag.add(1e-3 * static_cast<double>((Clock::now() - due).count()));
      const bool ok = variant_ == Variant::kKeyed ? write_keyed(static_cast<std::size_t>(a), k, t_s)
                                                  : write_plain(static_cast<std::uint32_t>(a), k, t_s, r);
      if (!ok) ++r.write_failures;
      if (k >= warm) r.sent += kSensors;
    }
  }
  r.cpu_s = bench::own_cpu_seconds() - cpu_start;
  r.lag_p99_us = lag.quantile_us(0.99);
  return r;
}

bool Writer::write_keyed(std::size_t a, std::int64_t k, double t_s) {
  auto& batch = batches_[a];
  batch.seq(static_cast<std::uint32_t>(k));
  for (auto& s : batch.samples()) {
    s.seq(static_cast<std::uint32_t>(k));
    loadbench::set_turning_motion(s, t_s);
  }
  const std::int64_t stamp = now_ns();
  for (auto& s : batch.samples()) s.stamp_ns(stamp);
  return writer_->write(&batch);
}

bool Writer::write_plain(std::uint32_t hub, std::int64_t k, double t_s, WriterResult& r) {
  void* memory = nullptr;
  if (writer_->loan_sample(memory) != ReturnCode_t::RETCODE_OK) {
    ++r.loan_failures;
    return false;
  }
  if (r.segment.empty()) {
    r.segment = mapped_file(memory);
    r.loaned_in_shared_pool = is_data_sharing_segment(r.segment);
  }
  // The pool puts CDR's 4-byte encapsulation before each sample, so a loan is only 4-byte aligned and a
  // PlainImuBatch& into it is undefined behaviour (UBSan: misaligned): the batch is built in an aligned
  // object of this writer's and copied into the loan whole (every field, so NO_LOAN_INITIALIZATION's stale
  // slot does not matter).
  PlainImuBatch& batch = plain_;
  batch.seq(static_cast<std::uint64_t>(k));
  batch.hub(hub);
  batch.count(kSensors);
  auto& samples = batch.samples();
  const TurningSensorReading motion = turning_sensor(t_s);
  for (std::uint32_t j = 0; j < kSensors; ++j) {
    samples[j].sensor(j);
    samples[j].seq(static_cast<std::uint32_t>(k));
    samples[j].gyro() = motion.gyro;
    samples[j].accel() = motion.accel;
    samples[j].mag() = motion.mag;
  }
  const std::int64_t stamp = now_ns();
  for (std::uint32_t j = 0; j < kSensors; ++j) samples[j].stamp_ns(stamp);
  std::memcpy(memory, &batch, sizeof batch);
  if (writer_->write(memory)) return true;
  writer_->discard_loan(memory);
  return false;
}

}  // namespace mocap::bench::zero_copy
