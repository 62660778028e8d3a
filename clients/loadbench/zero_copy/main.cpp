// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy: does an unkeyed, fixed-size batch with data-sharing beat mocapd's keyed ImuBatch
// over the SHM transport? Between two processes on this host (this one writes, a copy of itself
// started with --role reader takes), A hubs × 17 samples per tick at 1 kHz, each sample stamped with the
// steady clock right before its batch's write. Per variant: write → take latency of every sample, losses
// by each hub's batch sequence, and the CPU time of writer and reader. The variants alternate within each
// round (--repeat), so a noisy machine hits both alike; medians over the rounds are the result.
// How to run it: docs/performance.md; its figures: docs/results/2026-12-zero-copy.md.
#include <fastdds/rtps/resources/ResourceManagement.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "ImuSamplePubSubTypes.h"
#include "PlainImuBatchPubSubTypes.h"
#include "bench_config.hpp"
#include "mocap/clients/latency_histogram.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/qos.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/command_line.hpp"
#include "mocap/program/exit_codes.hpp"
#include "mocap/program/stop_signals.hpp"
#include "process.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace program = mocap::program;
namespace loadbench = mocap::clients::loadbench;
using Clock = std::chrono::steady_clock;
using mocap::zero_copy::PlainImuBatch;
using mocap::zero_copy::PlainImuSample;

/// How many samples a PlainImuBatch holds (a literal in the IDL).
constexpr std::size_t kBatchCapacity =
    std::tuple_size_v<std::remove_reference_t<decltype(std::declval<PlainImuBatch>().samples())>>;
// fastddsgen 2.3 declares these types plain without looking at padding: Fast DDS then treats the C++
// object as its CDR bytes (loan_sample, data-sharing), so any padding would shift every field after it.
// These are the CDR sizes (8 + 9 × 8 + 2 × 4; 8 + 32 × 88 + 2 × 4); plain_topic() also compares the type
// support's own size with sizeof, which only the running generated code can tell.
static_assert(sizeof(PlainImuSample) == 88, "PlainImuSample has padding: order its fields largest first");
static_assert(sizeof(PlainImuBatch) == 8 + kBatchCapacity * 88 + 8,
              "PlainImuBatch has padding: order its fields largest first");

constexpr int kSensors = 17;  ///< per hub: one actor's worth, as in mocap-bench
static_assert(kSensors <= static_cast<int>(kBatchCapacity));
constexpr const char* kPlainTopic = "mocap/bench/plain_imu_batch";
constexpr double kGravity = 9.81;
constexpr int kDefaultDomain = 95;

enum class Variant { kKeyed, kPlain };

const char* to_string(Variant v) { return v == Variant::kKeyed ? "keyed" : "plain"; }

/// What both processes agree on (the reader gets it on its command line).
struct Load {
  int actors = 10;
  double duration_s = 10.0;
  double warmup_s = 1.0;  ///< written but not counted: matching in both directions, first allocations
  double rate_hz = 1000.0;
  int depth = 8;  ///< keep_last batches per hub (mocapd's topics.imu_batch default)
  int domain = kDefaultDomain;
  [[nodiscard]] std::int64_t warm_ticks() const { return std::llround(warmup_s * rate_hz); }
  [[nodiscard]] std::int64_t measured_ticks() const {
    return std::max<std::int64_t>(1, std::llround(duration_s * rate_hz));
  }
  [[nodiscard]] std::uint64_t expected_samples() const {
    return static_cast<std::uint64_t>(measured_ticks()) * static_cast<std::uint64_t>(actors) * kSensors;
  }
};

/// The same reliability and history for both: mocapd's imu_batch QoS (best effort, keep_last `depth` per
/// hub). Keyed, each hub is an instance with a history of its own; unkeyed, all hubs share one instance,
/// so its depth is depth × hubs: the same time per hub before keep_last pushes a batch out.
mocap::dds::QosSpec batch_qos(const Load& load, Variant v) {
  if (v == Variant::kKeyed) return {.depth = load.depth};
  return {.depth = load.depth * load.actors, .max_instances = 1};
}

/// Data-sharing ON, not AUTO: AUTO silently falls back to the transport for a type or QoS that cannot share
/// (a key, no preallocated history), ON makes Fast DDS refuse the endpoint. The directory argument is
/// unused by Fast DDS 2.9, which takes the OS's shared-memory directory.
template <class Qos>
void share_data(Qos& qos) {
  qos.data_sharing().on("");
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_MEMORY_MODE;
}

double own_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// The file mapped at `p` in this process (/proc/self/maps), empty for anonymous memory: a loan inside
/// /dev/shm/fast_datasharing_* is the writer's data-sharing pool, read and written in place.
std::string mapped_file(const void* p) {
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    std::uintptr_t from = 0;
    std::uintptr_t to = 0;
    if (std::sscanf(line.c_str(), "%" SCNxPTR "-%" SCNxPTR, &from, &to) != 2) continue;
    if (address < from || address >= to) continue;
    const auto path = line.find('/');
    return path == std::string::npos ? std::string() : line.substr(path);
  }
  return {};
}

bool is_data_sharing_segment(const std::string& file) {
  return file.find("fast_datasharing") != std::string::npos;
}

/// Creates the plain type's topic and one publisher or subscriber on `participant` (deleted with it). The
/// generated type support is registered as it is: mocap::dds::Participant's DecodableType reports itself
/// unbounded, which data-sharing refuses.
fdds::Topic* plain_topic(mocap::dds::Participant& participant) {
  fdds::TypeSupport type(new mocap::zero_copy::PlainImuBatchPubSubType());
  if (!type->is_plain()) throw mocap::dds::DdsError("PlainImuBatch is not a plain type for Fast DDS");
  if (type->m_typeSize != sizeof(PlainImuBatch) + 4) {
    throw mocap::dds::DdsError("PlainImuBatch's CDR size " + std::to_string(type->m_typeSize - 4) +
                               " is not its C++ size " + std::to_string(sizeof(PlainImuBatch)));
  }
  if (type.register_type(participant.get()) != ReturnCode_t::RETCODE_OK)
    throw mocap::dds::DdsError("cannot register PlainImuBatch");
  auto* topic = participant.get()->create_topic(kPlainTopic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw mocap::dds::DdsError(std::string("cannot create topic ") + kPlainTopic);
  return topic;
}

void set_motion(std::array<double, 3>& gyro, std::array<double, 3>& accel, std::array<double, 3>& mag,
                double t_s) {
  gyro = {0.0, 0.0, 0.5};
  accel = {0.0, 0.0, kGravity};
  mag = {0.2 * std::sin(0.5 * t_s), 0.2 * std::cos(0.5 * t_s), -0.4};
}

void set_motion(mocap::ImuSample& s, double t_s) {
  s.gyro().x(0.0);
  s.gyro().y(0.0);
  s.gyro().z(0.5);
  s.accel().x(0.0);
  s.accel().y(0.0);
  s.accel().z(kGravity);
  s.mag().x(0.2 * std::sin(0.5 * t_s));
  s.mag().y(0.2 * std::cos(0.5 * t_s));
  s.mag().z(-0.4);
}

// ---- writer (this process) ------------------------------------------------------------------------------

struct WriterResult {
  std::uint64_t sent = 0;  ///< samples written in the measured window
  std::uint64_t write_failures = 0;
  std::uint64_t loan_failures = 0;
  double cpu_s = 0.0;  ///< this process over the measured window
  double lag_p99_us = 0.0;
  bool loaned_in_shared_pool = false;  ///< plain: the first loan lay in a data-sharing segment
  std::string segment;
};

class Writer {
 public:
  Writer(const Load& load, Variant variant)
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

  bool wait_matched(std::chrono::milliseconds timeout) {
    return mocap::dds::wait_for_readers(*writer_, 1, timeout);
  }

  /// Writes warm-up and measured ticks; a stop signal ends it early.
  WriterResult run() {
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
      if (k == warm) cpu_start = own_cpu_seconds();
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
    r.cpu_s = own_cpu_seconds() - cpu_start;
    r.lag_p99_us = lag.quantile_us(0.99);
    return r;
  }

 private:
  bool write_keyed(std::size_t a, std::int64_t k, double t_s) {
    auto& batch = batches_[a];
    batch.seq(static_cast<std::uint32_t>(k));
    for (auto& s : batch.samples()) {
      s.seq(static_cast<std::uint32_t>(k));
      set_motion(s, t_s);
    }
    const std::int64_t stamp = now_ns();
    for (auto& s : batch.samples()) s.stamp_ns(stamp);
    return writer_->write(&batch);
  }

  bool write_plain(std::uint32_t hub, std::int64_t k, double t_s, WriterResult& r) {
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
    for (std::uint32_t j = 0; j < kSensors; ++j) {
      samples[j].sensor(j);
      samples[j].seq(static_cast<std::uint32_t>(k));
      set_motion(samples[j].gyro(), samples[j].accel(), samples[j].mag(), t_s);
    }
    const std::int64_t stamp = now_ns();
    for (std::uint32_t j = 0; j < kSensors; ++j) samples[j].stamp_ns(stamp);
    std::memcpy(memory, &batch, sizeof batch);
    if (writer_->write(memory)) return true;
    writer_->discard_loan(memory);
    return false;
  }

  Load load_;
  Variant variant_;
  mocap::dds::Participant participant_;
  fdds::DataWriter* writer_ = nullptr;
  std::vector<mocap::ImuBatch> batches_;  ///< keyed: one per hub, built once, only numbers change
  PlainImuBatch plain_;                   ///< plain: the batch being built before its copy into a loan
};

// ---- reader (--role reader) -----------------------------------------------------------------------------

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
      cpu_start_ = own_cpu_seconds();
    }
    if (seq <= highest_[hub]) {
      ++out_of_order_;
      return;
    }
    highest_[hub] = seq;
    for (std::size_t i = 0; i < samples; ++i) histogram_.add(1e-3 * static_cast<double>(now - stamp(i)));
    received_ += samples;
    if (seq == last_ && ++hubs_done_ == highest_.size()) cpu_end_ = own_cpu_seconds();
  }

  [[nodiscard]] bool complete() const { return hubs_done_ == highest_.size(); }

  [[nodiscard]] nlohmann::json result() const {
    const double cpu_end = cpu_end_.value_or(own_cpu_seconds());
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

/// Takes until every hub's last measured batch arrived or a stop signal (the writer's SIGTERM after its
/// drain); writes the counts to `result_file`.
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

// ---- one pass, rounds, summary --------------------------------------------------------------------------

struct Pass {
  Variant variant = Variant::kKeyed;
  int round = 0;
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double writer_cpu_us = 0.0;  ///< per sample sent
  double reader_cpu_us = 0.0;  ///< per sample received
  double lag_p99_us = 0.0;
  std::uint64_t write_failures = 0;
  std::uint64_t overwritten = 0;  ///< plain: taken, then found reused by the writer (counted as lost)
  bool reader_in_place = false;   ///< the reader's first sample lay in a data-sharing segment
  bool data_sharing = false;      ///< and in the segment the writer loaned from
  std::string writer_segment;
  std::string reader_taken_from;
};

struct Options {
  Load load;
  int repeat = 3;
  double timeout_s = 10.0;
  double drain_s = 2.0;
  std::string log_dir;
};

std::string self_exe() {
  std::error_code ec;
  const auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program's path: " + ec.message());
  return path.string();
}

/// Starts the reader, writes the load, collects both sides; returns an exit code (kExitOk if measured).
int run_pass(const Options& o, Variant variant, int round, Pass& pass) {
  const std::string name = std::string(to_string(variant)) + "-" + std::to_string(round);
  const std::string log = o.log_dir + "/reader-" + name + ".log";
  const std::string result_file = o.log_dir + "/reader-" + name + ".json";
  const Load& l = o.load;
  loadbench::Spawned reader(
      {self_exe(), "--role", "reader", "--variant", to_string(variant), "--domain", std::to_string(l.domain),
       "--actors", std::to_string(l.actors), "--duration", std::to_string(l.duration_s), "--warmup",
       std::to_string(l.warmup_s), "--depth", std::to_string(l.depth), "--result", result_file},
      log);
  Writer writer(l, variant);
  if (!writer.wait_matched(std::chrono::milliseconds(std::llround(o.timeout_s * 1000)))) {
    std::fprintf(stderr, "mocap-bench-zero-copy: the %s reader did not match within %.0f s (log: %s)\n",
                 to_string(variant), o.timeout_s, log.c_str());
    return program::kExitTimeout;
  }
  const WriterResult w = writer.run();
  // The reader exits by itself once every hub's last batch arrived; one that lost a last batch is stopped.
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::llround(o.drain_s * 1000));
  while (reader.running() && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const int reader_exit = reader.stop(std::chrono::seconds(5));
  if (reader_exit != program::kExitOk) {
    std::fprintf(stderr, "mocap-bench-zero-copy: the %s reader exited with %d (log: %s)\n",
                 to_string(variant), reader_exit, log.c_str());
    return program::kExitRuntime;
  }
  nlohmann::json r;
  try {
    r = nlohmann::json::parse(std::ifstream(result_file));
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "mocap-bench-zero-copy: no result from the %s reader (%s; log: %s)\n",
                 to_string(variant), e.what(), log.c_str());
    return program::kExitRuntime;
  }
  pass.variant = variant;
  pass.round = round;
  pass.sent = w.sent;
  pass.received = r["received"];
  pass.lost = pass.sent > pass.received ? pass.sent - pass.received : 0;
  pass.p50_us = r["p50_us"];
  pass.p99_us = r["p99_us"];
  pass.max_us = r["max_us"];
  pass.writer_cpu_us = w.sent > 0 ? 1e6 * w.cpu_s / static_cast<double>(w.sent) : 0.0;
  const double reader_cpu_s = r["cpu_s"];
  pass.reader_cpu_us = pass.received > 0 ? 1e6 * reader_cpu_s / static_cast<double>(pass.received) : 0.0;
  pass.lag_p99_us = w.lag_p99_us;
  pass.write_failures = w.write_failures;
  pass.writer_segment = w.segment;
  pass.reader_taken_from = r["evidence"].value("taken_from", "");
  pass.overwritten = r["evidence"].value("overwritten", std::uint64_t{0});
  pass.reader_in_place = is_data_sharing_segment(pass.reader_taken_from);
  pass.data_sharing = w.loaned_in_shared_pool && pass.reader_in_place && pass.reader_taken_from == w.segment;
  return program::kExitOk;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Summary {
  std::size_t rounds = 0;
  double sent = 0, received = 0, lost = 0, p50 = 0, p99 = 0, max = 0, writer_cpu = 0, reader_cpu = 0;
  std::uint64_t write_failures = 0;  ///< over all rounds
  std::uint64_t overwritten = 0;     ///< over all rounds
  bool data_sharing = true;          ///< in every round
  bool reader_in_place = false;      ///< in any round
};

Summary summarize(const std::vector<Pass>& passes, Variant variant) {
  std::vector<double> sent, received, lost, p50, p99, max, writer_cpu, reader_cpu;
  Summary s;
  for (const auto& p : passes) {
    if (p.variant != variant) continue;
    sent.push_back(static_cast<double>(p.sent));
    received.push_back(static_cast<double>(p.received));
    lost.push_back(static_cast<double>(p.lost));
    p50.push_back(p.p50_us);
    p99.push_back(p.p99_us);
    max.push_back(p.max_us);
    writer_cpu.push_back(p.writer_cpu_us);
    reader_cpu.push_back(p.reader_cpu_us);
    s.write_failures += p.write_failures;
    s.overwritten += p.overwritten;
    s.data_sharing = s.data_sharing && p.data_sharing;
    s.reader_in_place = s.reader_in_place || p.reader_in_place;
  }
  s.rounds = sent.size();
  s.sent = median(sent);
  s.received = median(received);
  s.lost = median(lost);
  s.p50 = median(p50);
  s.p99 = median(p99);
  s.max = median(max);
  s.writer_cpu = median(writer_cpu);
  s.reader_cpu = median(reader_cpu);
  s.data_sharing = s.data_sharing && s.rounds > 0;
  return s;
}

void print_header(const char* first) {
  std::printf("%-8s %5s %9s %9s %7s %8s %8s %9s %10s %10s %8s %s\n", first, "round", "sent", "received",
              "lost", "p50_us", "p99_us", "max_us", "wr_cpu_us", "rd_cpu_us", "lag_p99", "data_sharing");
}

void print_pass(const Pass& p) {
  std::printf("%-8s %5d %9" PRIu64 " %9" PRIu64 " %7" PRIu64 " %8.0f %8.0f %9.0f %10.3f %10.3f %8.0f %s\n",
              to_string(p.variant), p.round, p.sent, p.received, p.lost, p.p50_us, p.p99_us, p.max_us,
              p.writer_cpu_us, p.reader_cpu_us, p.lag_p99_us, p.data_sharing ? "yes" : "no");
}

int run_rounds(Options& o) {
  if (o.log_dir.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "mocap-bench-zero-copy-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a directory in /tmp");
    o.log_dir = tmpl;
  }
  std::filesystem::create_directories(o.log_dir);
  const Load& l = o.load;
  const double load_start = loadbench::load_average();
  std::printf(
      "mocap-bench-zero-copy: %d hub(s) x %d samples x %.0f Hz = %.0f samples/s, %.1f s (+%.1f s warm-up) "
      "per "
      "pass, %d round(s), domain %d, keep_last %d per hub, best effort, load %.2f, logs %s\n",
      l.actors, kSensors, l.rate_hz, l.rate_hz * kSensors * l.actors, l.duration_s, l.warmup_s, o.repeat,
      l.domain, l.depth, load_start, o.log_dir.c_str());
  std::printf("keyed: mocap::ImuBatch on %s, SHM transport; plain: %s on %s, data-sharing ON + loan_sample\n",
              mocap::dds::kImuBatchTopic, "mocap::zero_copy::PlainImuBatch", kPlainTopic);
  print_header("variant");
  std::fflush(stdout);
  std::vector<Pass> passes;
  for (int round = 1; round <= o.repeat && !program::stop_requested(); ++round) {
    // Alternate which goes first, so neither always runs right after the other's teardown.
    const bool keyed_first = round % 2 == 1;
    for (const Variant v :
         {keyed_first ? Variant::kKeyed : Variant::kPlain, keyed_first ? Variant::kPlain : Variant::kKeyed}) {
      if (program::stop_requested()) break;
      Pass p;
      if (const int rc = run_pass(o, v, round, p)) return rc;
      print_pass(p);
      std::fflush(stdout);
      passes.push_back(p);
    }
  }
  const double load_end = loadbench::load_average();
  const Summary keyed = summarize(passes, Variant::kKeyed);
  const Summary plain = summarize(passes, Variant::kPlain);
  std::printf("\nmedians over rounds (load %.2f -> %.2f)\n", load_start, load_end);
  std::printf("%-8s %6s %9s %9s %7s %8s %8s %9s %10s %10s %s\n", "variant", "rounds", "sent", "received",
              "lost", "p50_us", "p99_us", "max_us", "wr_cpu_us", "rd_cpu_us", "data_sharing");
  for (const auto& [v, s] : {std::pair{Variant::kKeyed, keyed}, std::pair{Variant::kPlain, plain}}) {
    if (s.rounds == 0) continue;  // stopped before its first pass
    std::printf("%-8s %6zu %9.0f %9.0f %7.0f %8.0f %8.0f %9.0f %10.3f %10.3f %s\n", to_string(v), s.rounds,
                s.sent, s.received, s.lost, s.p50, s.p99, s.max, s.writer_cpu, s.reader_cpu,
                s.data_sharing ? "yes" : "no");
  }
  const auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  std::printf("plain/keyed: p50 %.2f, p99 %.2f, writer CPU %.2f, reader CPU %.2f\n",
              ratio(plain.p50, keyed.p50), ratio(plain.p99, keyed.p99),
              ratio(plain.writer_cpu, keyed.writer_cpu), ratio(plain.reader_cpu, keyed.reader_cpu));
  if (plain.rounds > 0) {
    const auto& last = *std::find_if(passes.rbegin(), passes.rend(),
                                     [](const Pass& p) { return p.variant == Variant::kPlain; });
    std::printf("data-sharing %s: writer loans in %s, reader takes its loans from %s\n",
                plain.data_sharing ? "in use in every plain round" : "NOT in use",
                last.writer_segment.empty() ? "(no loan)" : last.writer_segment.c_str(),
                last.reader_taken_from.empty() ? "(private memory)" : last.reader_taken_from.c_str());
  }
  for (const auto& [v, s] : {std::pair{Variant::kKeyed, keyed}, std::pair{Variant::kPlain, plain}}) {
    const nlohmann::json j = {{"tool", "mocap-bench-zero-copy"},
                              {"variant", to_string(v)},
                              {"rounds", s.rounds},
                              {"actors", l.actors},
                              {"samples_per_batch", kSensors},
                              {"rate_hz", l.rate_hz},
                              {"duration_s", l.duration_s},
                              {"depth_per_hub", l.depth},
                              {"load_start", load_start},
                              {"load_end", load_end},
                              {"interrupted", program::stop_requested()},
                              {"data_sharing", s.data_sharing},
                              {"reader_in_place", s.reader_in_place},
                              {"sent", s.sent},
                              {"received", s.received},
                              {"lost", s.lost},
                              {"write_failures", s.write_failures},
                              {"overwritten", s.overwritten},
                              {"p50_us", s.p50},
                              {"p99_us", s.p99},
                              {"max_us", s.max},
                              {"writer_cpu_us_per_sample", s.writer_cpu},
                              {"reader_cpu_us_per_sample", s.reader_cpu}};
    std::printf("%s\n", j.dump().c_str());
  }
  // A plain variant that fell back to the transport measured something else: not a result.
  if (plain.rounds > 0 && !plain.data_sharing) {
    std::fprintf(stderr, "mocap-bench-zero-copy: data-sharing was not in use for the plain variant\n");
    return program::kExitRuntime;
  }
  return program::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mocap-bench-zero-copy: A hubs x 17 samples at 1 kHz between two processes, mocapd's keyed ImuBatch "
      "over SHM against an unkeyed plain batch with data-sharing and loan_sample, in alternating rounds"};
  program::add_conventions(
      app, "mocap-bench-zero-copy",
      "Starts its reader as a second process (itself with --role reader; logs in --log-dir) on --domain. "
      "Prints a table per pass, the medians over rounds and one JSON line per variant. Exits 0 when "
      "measured (losses are reported, not an error), 4 when the reader did not match within --timeout, 3 "
      "when a DDS entity could not be created, the reader failed or data-sharing was not in use.");
  Options o;
  std::string role = "bench";
  std::string variant = "keyed";
  std::string result_file;
  app.add_option("--actors", o.load.actors, "hubs (actors), 17 samples each per tick")
      ->check(CLI::Range(1, 100));
  app.add_option("--duration", o.load.duration_s, "measured seconds per pass")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--warmup", o.load.warmup_s, "seconds written first and not counted")
      ->check(CLI::Range(0.1, 60.0));
  app.add_option("--repeat", o.repeat, "rounds (each: both variants); medians over them")
      ->check(CLI::Range(1, 20));
  app.add_option("--depth", o.load.depth, "keep_last batches per hub")->check(CLI::Range(1, 1000));
  app.add_option("--domain", o.load.domain, "DDS domain")->capture_default_str()->check(CLI::Range(0, 232));
  app.add_option("--timeout", o.timeout_s, "seconds to wait for the reader to match")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 120.0));
  app.add_option("--log-dir", o.log_dir,
                 "where the reader's logs and results go (default: a new directory "
                 "under /tmp)");
  // The reader process's side of the command line; not for people.
  app.add_option("--role", role)->check(CLI::IsMember({"bench", "reader"}))->group("");
  app.add_option("--variant", variant)->check(CLI::IsMember({"keyed", "plain"}))->group("");
  app.add_option("--result", result_file)->group("");
  if (const auto rc = program::parse_command_line(app, argc, argv)) return *rc;
  if (role == "reader" && result_file.empty()) {
    std::fprintf(stderr, "mocap-bench-zero-copy: --role reader needs --result\n");
    return program::kExitUsage;
  }
  program::install_stop_signals();
  try {
    if (role == "reader")
      return run_reader(o.load, variant == "plain" ? Variant::kPlain : Variant::kKeyed, result_file);
    return run_rounds(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocap-bench-zero-copy: %s\n", e.what());
    return program::kExitRuntime;
  }
}
