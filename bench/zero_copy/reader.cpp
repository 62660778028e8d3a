// SPDX-License-Identifier: MIT
#include "reader.hpp"

#include <cstring>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "ImuSamplePubSubTypes.h"
#include "bench_config.hpp"
#include "mocap/bench/bench_stats.hpp"
#include "mocap/clients/latency_histogram.hpp"
#include "mocap/dds/qos.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"

namespace mocap::bench::zero_copy {

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace program = mocap::program;
namespace loadbench = mocap::clients::loadbench;

/// Counts the measured window's batches of every hub and the latency of each of their samples.
class Counter {
 public:
  explicit Counter(const Load& load)
      : load_(load),
        first_(load.warm_ticks()),
        last_(load.warm_ticks() + load.measured_ticks() - 1),
        highest_(static_cast<std::size_t>(load.actors), -1) {}

  /// One batch of `samples` taken at `now` (steady ns); `stamp(i)` is sample i's write stamp.
  template <class Stamp>
  void on_batch(std::size_t hub, std::int64_t seq, std::size_t samples, std::int64_t now, Stamp&& stamp) {
    if (hub >= highest_.size() || seq < first_ || seq > last_) return;
    if (!started_) {
      started_ = true;
      cpu_start_ = bench::own_cpu_seconds();
    }
    if (seq <= highest_[hub]) {
      ++out_of_order_;
      return;
    }
    highest_[hub] = seq;
    for (std::size_t i = 0; i < samples; ++i) histogram_.add(1e-3 * static_cast<double>(now - stamp(i)));
    received_ += samples;
    if (seq == last_ && ++hubs_done_ == highest_.size()) cpu_end_ = bench::own_cpu_seconds();
  }

  [[nodiscard]] bool complete() const { return hubs_done_ == highest_.size(); }

  [[nodiscard]] nlohmann::json result() const {
    const double cpu_end = cpu_end_.value_or(bench::own_cpu_seconds());
    const auto stats = histogram_.stats(load_.expected_samples());
    return {{"received", received_},  {"out_of_order", out_of_order_},
            {"p50_us", stats.p50_us}, {"p99_us", stats.p99_us},
            {"max_us", stats.max_us}, {"cpu_s", started_ ? cpu_end - cpu_start_ : 0.0}};
  }

 private:
  Load load_;
  std::int64_t first_;
  std::int64_t last_;
  std::vector<std::int64_t> highest_;  ///< per hub, the highest counted batch sequence so far
  std::size_t hubs_done_ = 0;
  mocap::clients::LatencyHistogram histogram_;
  std::uint64_t received_ = 0;
  std::uint64_t out_of_order_ = 0;
  bool started_ = false;
  double cpu_start_ = 0.0;
  std::optional<double> cpu_end_;
};

}  // namespace

int run_reader(const Load& load, Variant variant, const std::string& result_file) {
  mocap::dds::Participant participant(load.domain, {}, "mocap-bench-zero-copy-reader");
  const auto spec = batch_qos(load, variant);
  Counter counter(load);
  nlohmann::json evidence;
  const auto done = [&] { return program::stop_requested() || counter.complete(); };
  if (variant == Variant::kKeyed) {
    // As mocapd reads it: the project's reader (with its well-formedness filter) and loaned takes.
    auto* reader = participant.make_reader<mocap::ImuBatchPubSubType>(mocap::dds::kImuBatchTopic, spec);
    const loadbench::Volume volume{load.actors, kSensors};
    mocap::dds::take_loop<mocap::ImuBatch>(
        *reader, nullptr, done, [&](const mocap::ImuBatch& b, const fdds::SampleInfo& /*info*/) {
          const auto now = now_ns();
          if (evidence.is_null()) evidence = {{"taken_from", mapped_file(&b)}};
          if (b.samples().empty()) return;
          const auto index = loadbench::sensor_index(
              volume,
              std::string_view(b.samples()[0].sensor_id().c_str(), b.samples()[0].sensor_id().size()));
          if (!index) return;
          counter.on_batch(*index / kSensors, b.seq(), b.samples().size(), now,
                           [&](std::size_t i) { return b.samples()[i].stamp_ns(); });
        });
  } else {
    auto* topic = plain_topic(participant);
    auto* subscriber = participant.get()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber == nullptr) throw mocap::dds::DdsError("cannot create a subscriber");
    auto qos = mocap::dds::reader_qos(spec);
    share_data(qos);
    auto* reader = subscriber->create_datareader(topic, qos);
    if (reader == nullptr) {
      throw mocap::dds::DdsError(std::string("cannot create a data-sharing reader on ") + kPlainTopic +
                                 " (Fast DDS's error above says why)");
    }
    std::uint64_t overwritten = 0;
    PlainImuBatch b;
    const auto on_sample = [&](const void* raw, const fdds::SampleInfo& info) {
      const auto now = now_ns();
      if (evidence.is_null()) evidence = {{"taken_from", mapped_file(raw)}};
      // Copy out first, then ask whether the writer reused the slot meanwhile (keep_last let it), which
      // would make the copy garbage.
      // As bytes, as Fast DDS itself copies a plain type (fastddsgen declares a copy assignment of its own).
      std::memcpy(static_cast<void*>(&b), raw, sizeof b);
      if (!reader->is_sample_valid(raw, &info)) {
        ++overwritten;
        return;
      }
      const std::size_t n = std::min<std::size_t>(b.count(), b.samples().size());
      counter.on_batch(static_cast<std::size_t>(b.hub()), static_cast<std::int64_t>(b.seq()), n, now,
                       [&](std::size_t i) { return b.samples()[i].stamp_ns(); });
    };
    // Not take_loop: it hands on a PlainImuBatch& into the writer's pool, only 4-byte aligned (see
    // write_plain). Each loaned sample is read as bytes from the sequence's buffer instead.
    auto& condition = reader->get_statuscondition();
    condition.set_enabled_statuses(fdds::StatusMask::data_available());
    fdds::WaitSet waitset;
    waitset.attach_condition(condition);
    fdds::ConditionSeq active;
    while (!done()) {
      waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
      fdds::LoanableSequence<PlainImuBatch> samples;
      fdds::SampleInfoSeq infos;
      while (reader->take(samples, infos, mocap::dds::kTakeBatch) == ReturnCode_t::RETCODE_OK) {
        for (fdds::LoanableCollection::size_type i = 0; i < samples.length(); ++i) {
          if (infos[i].valid_data) on_sample(samples.buffer()[i], infos[i]);
        }
        reader->return_loan(samples, infos);
      }
    }
    evidence["overwritten"] = overwritten;
  }
  auto out = counter.result();
  out["evidence"] = evidence;
  std::ofstream(result_file) << out.dump() << "\n";
  return program::kExitOk;
}

}  // namespace mocap::bench::zero_copy
