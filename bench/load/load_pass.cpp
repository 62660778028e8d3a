// SPDX-License-Identifier: MIT
#include "load_pass.hpp"

#include <sys/prctl.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/bench/bench_stats.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/program/stop_signals.hpp"
#include "process.hpp"
#include "turning_sample.hpp"

namespace mocap::clients::loadbench {

namespace {

using Clock = std::chrono::steady_clock;

/// Write times kept per sensor: a reply later than this many periods is not matched (4 s at 1 kHz).
constexpr std::int64_t kRing = 4096;
/// The sensors' clock starts here (any positive value); stamp = kStampBase + seq × period.
constexpr std::int64_t kStampBase = 1'000'000'000;

std::int64_t ns_of(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

}  // namespace

LoadPass::LoadPass(const server::ServerConfig& config, const PassOptions& options, bool daemon)
    : options_(options),
      period_ns_(std::llround(1e9 / options.rate_hz)),
      min_warm_ticks_(std::llround(options.warmup_s * options.rate_hz)),
      max_warm_ticks_(min_warm_ticks_ + std::llround(10.0 * options.rate_hz)),
      measured_ticks_(std::max<std::int64_t>(1, std::llround(options.duration_s * options.rate_hz))),
      warm_ticks_(max_warm_ticks_),
      participant_(config.domain, config.transport, "mocap-bench"),
      writer_(options.batch
                  ? participant_.make_writer<mocap::ImuBatchPubSubType>(dds::kImuBatchTopic,
                                                                        config.topics.imu_batch)
                  : participant_.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, config.topics.imu)),
      reader_(options.batch ? participant_.make_reader<mocap::SegmentBatchPubSubType>(dds::kSegmentBatchTopic,
                                                                                      config.topics.segments)
                            : participant_.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic,
                                                                                      config.topics.segment)),
      counting_(options.batch && daemon ? Counting::kDaemonCounters : Counting::kReplies),
      write_ns_(new std::atomic<std::int64_t>[options.volume.total() * kRing]),
      tracks_(options.volume.total()) {
  if (daemon) {
    status_reader_ =
        participant_.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config.topics.status);
  }
  for (std::size_t i = 0; i < options.volume.total() * kRing; ++i) write_ns_[i].store(0);
  const Volume& v = options.volume;
  if (options.batch) {
    batches_.resize(static_cast<std::size_t>(v.actors));
    for (std::size_t a = 0; a < batches_.size(); ++a) {
      batches_[a].hub(actor_name(a));
      batches_[a].samples().resize(static_cast<std::size_t>(v.sensors));
    }
  } else {
    samples_.resize(v.total());
  }
  for (std::size_t i = 0; i < v.total(); ++i) sample(i).sensor_id(sensor_id(v, i));
  receiver_ = std::thread([this] {
    const auto done = [this] { return receiving_done_.load(); };
    if (options_.batch) {
      dds::take_loop<mocap::SegmentBatch>(*reader_, &stop_receiving_, done,
                                          [this](const mocap::SegmentBatch& b, const auto& /*info*/) {
                                            const auto now = Clock::now();
                                            bool counted = false;
                                            for (const auto& s : b.segments()) counted |= on_reply(s, now);
                                            if (counted) ++messages_;
                                          });
    } else {
      dds::take_loop<mocap::SegmentState>(*reader_, &stop_receiving_, done,
                                          [this](const mocap::SegmentState& s, const auto& /*info*/) {
                                            if (on_reply(s, Clock::now())) ++messages_;
                                          });
    }
  });
}

LoadPass::~LoadPass() {
  receiving_done_.store(true);
  stop_receiving_.set_trigger_value(true);
  receiver_.join();
}

bool LoadPass::wait_matched(std::chrono::milliseconds timeout) {
  return dds::wait_for_readers(*writer_, 1, timeout) && dds::wait_for_writers(*reader_, 1, timeout);
}

std::size_t LoadPass::ring_slot(std::size_t sensor, std::int64_t seq) const {
  return sensor * static_cast<std::size_t>(kRing) + static_cast<std::size_t>(seq % kRing);
}

mocap::ImuSample& LoadPass::sample(std::size_t sensor) {
  if (batches_.empty()) return samples_[sensor];
  const auto sensors = static_cast<std::size_t>(options_.volume.sensors);
  return batches_[sensor / sensors].samples()[sensor % sensors];
}

bool LoadPass::on_reply(const mocap::SegmentState& reply, Clock::time_point now) {
  const auto index = sensor_index(options_.volume, {reply.sensor_id().c_str(), reply.sensor_id().size()});
  const std::int64_t stamp_ns = reply.stamp_ns();
  if (!index || stamp_ns < kStampBase || (stamp_ns - kStampBase) % period_ns_ != 0) return false;
  const std::int64_t seq = (stamp_ns - kStampBase) / period_ns_;
  SensorTrack& track = tracks_[*index];
  const std::int64_t warm = warm_ticks_.load(std::memory_order_acquire);
  if (seq < warm) {
    if (!track.answered) {
      track.answered = true;
      sensors_answered_.fetch_add(1, std::memory_order_release);
    }
    if (seq > track.base_seq) {
      track.base_seq = seq;
      track.base_accepted = reply.accepted();
      track.base_rejected = reply.rejected();
    }
    return false;
  }
  if (seq >= warm + measured_ticks_) return false;
  if (track.next_seq < warm) track.next_seq = warm;
  if (seq <= track.highest) {
    ++out_of_order_;
    return false;
  }
  const std::int64_t written = write_ns_[ring_slot(*index, seq)].load(std::memory_order_acquire);
  const std::int64_t latency_ns = ns_of(now) - written;
  if (written == 0 || latency_ns < 0 || latency_ns > kRing * period_ns_) {
    ++out_of_order_;  // the write time was overwritten: a reply older than the ring
    return false;
  }
  if (track.base_seq < 0) {  // no warm-up reply: the counters start at this one
    track.base_seq = seq;
    track.base_accepted = reply.accepted();
    track.base_rejected = reply.rejected();
  }
  track.last_accepted = reply.accepted();
  track.last_rejected = reply.rejected();
  sequence_gaps_ += static_cast<std::uint64_t>(seq - track.next_seq);
  max_reply_gap_ = std::max(max_reply_gap_, seq - track.next_seq + 1);
  track.next_seq = seq + 1;
  track.highest = seq;
  if (seq == warm + measured_ticks_ - 1) sensors_final_.fetch_add(1, std::memory_order_release);
  histogram_.add(1e-3 * static_cast<double>(latency_ns));
  if (received_.load(std::memory_order_relaxed) == 0) first_reply_ = now;
  last_reply_ = now;
  received_.fetch_add(1, std::memory_order_release);
  return true;
}

void LoadPass::write_actor(std::size_t a, std::int64_t k, PassResult& r) {
  const auto sensors = static_cast<std::size_t>(options_.volume.sensors);
  if (batches_.empty()) {
    for (std::size_t i = a * sensors; i < (a + 1) * sensors; ++i) {
      write_ns_[ring_slot(i, k)].store(ns_of(Clock::now()), std::memory_order_release);
      if (!writer_->write(&samples_[i])) ++r.write_failures;
    }
    return;
  }
  // One write for the actor's samples: each one's latency starts here.
  const std::int64_t now = ns_of(Clock::now());
  for (std::size_t i = a * sensors; i < (a + 1) * sensors; ++i) {
    write_ns_[ring_slot(i, k)].store(now, std::memory_order_release);
  }
  if (!writer_->write(&batches_[a])) ++r.write_failures;
}

void LoadPass::count(PassResult& r, std::int64_t warm) const {
  const auto sensors = static_cast<std::size_t>(options_.volume.sensors);
  const std::int64_t last = warm + measured_ticks_ - 1;
  std::uint64_t lost = 0;
  std::uint64_t rejected = 0;
  std::vector<bool> actor_complete(static_cast<std::size_t>(options_.volume.actors), true);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const SensorTrack& t = tracks_[i];
    if (t.highest != last) actor_complete[i / sensors] = false;
    if (counting_ != Counting::kDaemonCounters) continue;
    if (t.highest < 0) {
      lost += static_cast<std::uint64_t>(measured_ticks_);
      continue;
    }
    // A base inside the window: the samples before it are counted as lost (the filter's counters
    // before them are unknown); from it to the last reply, what the filter did not count; after the
    // last reply, everything.
    const std::int64_t before = std::max<std::int64_t>(0, t.base_seq - warm);
    const auto between = static_cast<std::uint64_t>(t.highest - t.base_seq);
    const std::uint64_t counted = (t.last_accepted - t.base_accepted) + (t.last_rejected - t.base_rejected);
    lost +=
        static_cast<std::uint64_t>(before + (last - t.highest)) + (between > counted ? between - counted : 0);
    rejected += t.last_rejected - t.base_rejected;
  }
  r.lost = counting_ == Counting::kDaemonCounters ? lost : (r.sent > r.received ? r.sent - r.received : 0);
  r.rejected = rejected;
  r.actors_complete =
      static_cast<std::size_t>(std::count(actor_complete.begin(), actor_complete.end(), true));
}

PassResult LoadPass::run(pid_t target) {
  // The default 50 µs timer slack would make every sleep_until that late: the pacing wants better.
  prctl(PR_SET_TIMERSLACK, 1UL);
  PassResult r;
  const Volume& v = options_.volume;
  const auto sensors = static_cast<std::size_t>(v.sensors);
  const auto period = std::chrono::nanoseconds(period_ns_);
  const auto actor_offset = period / v.actors;  // actor hubs are not synchronised: spread them
  std::vector<double> phases(v.total());
  for (std::size_t i = 0; i < phases.size(); ++i) phases[i] = 0.37 * static_cast<double>(i);
  LatencyHistogram lag;
  std::optional<double> cpu_start;
  double bench_cpu_start = 0.0;
  Clock::time_point window_start;
  Clock::time_point window_end;
  const auto rate_ticks = static_cast<std::int64_t>(std::max(1.0, std::round(options_.rate_hz)));
  const auto t0 = Clock::now() + std::chrono::milliseconds(10);
  std::int64_t warm = max_warm_ticks_;
  for (std::int64_t k = 0; k < warm + measured_ticks_ && !program::stop_requested(); ++k) {
    if (k < warm && k >= min_warm_ticks_ &&
        (sensors_answered_.load(std::memory_order_acquire) == v.total() || k == max_warm_ticks_ - 1)) {
      warm = k + 1;  // counting starts with the next tick
      warm_ticks_.store(warm, std::memory_order_release);
    }
    if (k == warm) {
      window_start = Clock::now();
      cpu_start = cpu_seconds(target);
      bench_cpu_start = bench::own_cpu_seconds();
      r.rss_kb_start = rss_kb(target).value_or(-1);
      r.rss_kb_min = r.rss_kb_max = r.rss_kb_start;
    } else if (k > warm && (k - warm) % rate_ticks == 0) {
      const long rss = rss_kb(target).value_or(-1);
      r.rss_kb_min = std::min(r.rss_kb_min, rss);
      r.rss_kb_max = std::max(r.rss_kb_max, rss);
    }
    const double t_s = static_cast<double>(k) / options_.rate_hz;
    for (int a = 0; a < v.actors; ++a) {
      const auto due = t0 + k * period + a * actor_offset;
      std::this_thread::sleep_until(due);
      const auto late = Clock::now() - due;
      if (k >= warm) lag.add(1e-3 * static_cast<double>(late.count()));
      for (std::size_t j = 0; j < sensors; ++j) {
        const std::size_t i = static_cast<std::size_t>(a) * sensors + j;
        mocap::ImuSample& s = sample(i);
        s.seq(static_cast<std::uint32_t>(k));
        s.stamp_ns(kStampBase + k * period_ns_);
        set_turning_motion(s, t_s, phases[i]);
      }
      write_actor(static_cast<std::size_t>(a), k, r);
    }
    r.written += sensors * static_cast<std::size_t>(v.actors);
    if (k >= warm) r.sent += sensors * static_cast<std::size_t>(v.actors);
  }
  window_end = Clock::now();
  r.warmup_s = std::chrono::duration<double>(window_start - t0).count();
  if (cpu_start) {
    if (const auto cpu_end = cpu_seconds(target)) r.cpu_s = *cpu_end - *cpu_start;
  }
  r.bench_cpu_s = bench::own_cpu_seconds() - bench_cpu_start;
  r.rss_kb_end = rss_kb(target).value_or(-1);
  r.rss_kb_min = std::min(r.rss_kb_min, r.rss_kb_end);
  r.rss_kb_max = std::max(r.rss_kb_max, r.rss_kb_end);
  const auto drain_until = Clock::now() + std::chrono::milliseconds(std::llround(options_.drain_s * 1000));
  // The replies still in flight: every sample's, or (newest estimates only) every sensor's last one.
  const auto drained = [&] {
    return counting_ == Counting::kDaemonCounters
               ? sensors_final_.load(std::memory_order_acquire) == tracks_.size()
               : received_.load(std::memory_order_acquire) >= r.sent;
  };
  while (!drained() && Clock::now() < drain_until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  receiving_done_.store(true);
  stop_receiving_.set_trigger_value(true);
  receiver_.join();
  receiver_ = std::thread([] {});  // the destructor joins something
  r.batch = options_.batch;
  r.counting = counting_;
  r.received = received_.load();
  r.messages = messages_;
  count(r, warm);
  r.sequence_gaps = sequence_gaps_;
  r.max_reply_gap = max_reply_gap_;
  r.out_of_order = out_of_order_;
  r.latency = histogram_.stats(r.sent);
  r.window_s = std::chrono::duration<double>(window_end - window_start).count();
  r.send_rate_hz = r.window_s > 0 ? static_cast<double>(r.sent) / r.window_s : 0.0;
  const double reply_s = std::chrono::duration<double>(last_reply_ - first_reply_).count();
  r.output_rate_hz = reply_s > 0 ? static_cast<double>(r.received) / reply_s : 0.0;
  r.send_lag_max_us = lag.max_us();
  r.send_lag_p99_us = lag.quantile_us(0.99);
  if (r.cpu_s >= 0 && r.sent > 0) r.cpu_us_per_sample = 1e6 * r.cpu_s / static_cast<double>(r.sent);
  if (r.cpu_s >= 0 && r.received > 0) r.cpu_us_per_reply = 1e6 * r.cpu_s / static_cast<double>(r.received);
  return r;
}

void LoadPass::read_status(PassResult& result, std::chrono::milliseconds timeout) {
  if (status_reader_ == nullptr) return;
  namespace fdds = eprosima::fastdds::dds;
  const auto deadline = Clock::now() + timeout;
  mocap::ServerStatus status;
  fdds::SampleInfo info;
  bool have = false;
  // The last status mocapd wrote (at exit) is the newest one: keep taking until none is left.
  while (Clock::now() < deadline) {
    bool got = false;
    while (status_reader_->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) got = have = true;
    }
    if (have && !got) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!have) return;
  std::uint64_t accepted = 0;
  std::uint64_t gaps = 0;
  std::uint64_t rejected = 0;
  for (const auto& sensor : status.sensors()) {
    accepted += sensor.accepted();
    gaps += sensor.sequence_gaps();
    rejected += sensor.rejected_non_finite() + sensor.rejected_out_of_range() + sensor.rejected_stamp_order();
  }
  result.daemon_accepted = accepted;
  result.daemon_input_gaps = gaps;
  result.daemon_rejected = rejected;
  result.daemon_samples_lost = status.samples_lost();
  result.daemon_samples_rejected = status.samples_rejected();
  result.daemon_overloaded_turns = status.overloaded_turns();
}

}  // namespace mocap::clients::loadbench
