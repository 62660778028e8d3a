// SPDX-License-Identifier: MIT
#include "daemon.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <thread>

#include "CommandPubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "clock.hpp"
#include "command_request.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/write.hpp"
#include "mocap/server/config_reload.hpp"
#include "mocap/text/names.hpp"
#include "publish_cadence.hpp"
#include "wait_set.hpp"
#include "whose.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;
using text::escaped;

static_assert(kMaxActors == mocap::ACTORS_LENGTH && kMaxSegmentsPerActor == mocap::SEGMENTS_LENGTH &&
                  kMaxSensors == mocap::SENSORS_LENGTH,
              "config.hpp's bounds are the wire's");

namespace {

/// Samples a worker's buffers hold: a turn's and a batch's more. A worker a whole buffer behind makes the
/// ingest thread wait for it rather than allocate.
constexpr std::size_t kWorkerBuffer = 2 * ImuInputs::kTurnBound;

/// A daemon of a hot-standby pair announces its participant with its liveliness lease, so that readers
/// drop it that soon after it dies (TransportSpec::lease_s says why the writers' lease is not enough).
dds::TransportSpec daemon_transport(const ServerConfig& config) {
  dds::TransportSpec transport = config.transport;
  if (config.ownership_strength) transport.lease_s = config.liveliness_lease_s;
  return transport;
}

/// How long a starting daemon listens for the daemons already running: it announces itself 10 times in
/// 0.5 s (participant_qos), and a peer answers the first announcement it hears.
constexpr auto kPeerDiscoveryWait = std::chrono::milliseconds(500);

std::string host_name() {
  std::array<char, 256> name{};
  if (gethostname(name.data(), name.size() - 1) != 0) return {};
  return name.data();
}

}  // namespace

Daemon::Daemon(const ServerConfig& config, std::function<void()> on_fatal)
    : config_(config),
      on_fatal_(std::move(on_fatal)),
      sensor_filter_(sensor_ids(config_), unknown_),
      batch_filter_(unknown_),
      announcement_(announcement_of(config_, host_name(), getpid(), wall_ns() / 1'000'000)),
      participant_(config_.domain, daemon_transport(config_), config_.name, announcement_text(announcement_)),
      inputs_(
          participant_, config_, sensor_filter_, batch_filter_,
          [this](std::string_view id, std::uint32_t seq, const filters::ImuSample& s) { route(id, seq, s); }),
      writers_(*participant_.make_writer<mocap::SegmentStatePubSubType>(
                   dds::kSegmentTopic, config_.topics.segment, &segment_matches_),
               *participant_.make_writer<mocap::SegmentBatchPubSubType>(
                   dds::kSegmentBatchTopic, config_.topics.segments, &segment_batch_matches_),
               *participant_.make_writer<mocap::SkeletonFramePubSubType>(
                   dds::kSkeletonTopic, config_.topics.skeleton, &skeleton_matches_),
               publish_failures_),
      status_writer_(
          participant_.make_writer<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config_.topics.status)),
      command_reader_(
          participant_.make_reader<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command)),
      pool_(
          std::min<std::size_t>(static_cast<std::size_t>(config_.workers), config_.actors.size()),
          kWorkerBuffer, [this](std::size_t w, std::span<const RoutedSample> handed) { work(w, handed); },
          [this] { worker_done_.set_trigger_value(true); },
          [this](std::size_t w, const std::string& error) { on_worker_failure(w, error); }),
      frame_owed_(pool_.size(), false),
      calibration_([this] { pool_.wait_idle(); }),
      commands_(config_, calibration_, [this] { pool_.wait_idle(); }) {
  for (std::size_t i = 0; i < config_.actors.size(); ++i) {
    ActorPipeline& actor = actors_.emplace_back(config_, i, writers_);
    rates_.emplace_back();
    for (const auto& segment : config_.actors[i].skeleton.segments) actor_of_sensor_[segment.sensor] = i;
    CalibrationChannel* channel = nullptr;
    if (config_.ownership_strength)
      channel =
          &channels_.emplace_back(participant_, config_.name, actor.name(), *config_.ownership_strength);
    calibration_.add(config_, i, actor.bank(), channel);
  }
  refuse_beside_another_daemon();
}

void Daemon::refuse_beside_another_daemon() const {
  const auto deadline = Clock::now() + kPeerDiscoveryWait;
  while (true) {
    for (const auto& text : participant_.peer_user_data()) {
      const auto other = parse_announcement(text);
      if (!other) continue;
      if (const auto problem = duplicate_problem(announcement_, *other)) throw std::runtime_error(*problem);
    }
    if (Clock::now() >= deadline) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

Daemon::~Daemon() { stop(); }

void Daemon::start() {
  if (!ingest_.joinable()) ingest_ = std::thread([this] { ingest_loop(); });
}

void Daemon::stop() {
  if (!ingest_.joinable()) return;
  spdlog::info("stopping: draining what was received");
  drain_and_exit_.set_trigger_value(true);
  ingest_.join();
}

void Daemon::reload(const ServerConfig& config) { reload_.post(config); }

void Daemon::ingest_loop() {
  pthread_setname_np(pthread_self(), "mocapd-ingest");
  // No exception may leave the thread (it would end the process without a word): log it, report it.
  try {
    pool_.start();
    if (!pool_.empty()) spdlog::info("{} workers filter the {} actors", pool_.size(), actors_.size());
    run();
  } catch (const std::exception& e) {
    spdlog::critical("ingest stopped: {}", e.what());
    failed_.store(true);
  } catch (...) {
    spdlog::critical("ingest stopped: unknown exception");
    failed_.store(true);
  }
  pool_.stop();
  if (failed_.load() && on_fatal_) on_fatal_();
}

void Daemon::on_worker_failure(std::size_t worker, const std::string& error) {
  spdlog::critical("worker {} stopped: {}", worker + 1, error);
  failed_.store(true);
  if (on_fatal_) on_fatal_();
}

void Daemon::run() {
  fdds::WaitSet waitset;
  inputs_.attach(waitset);
  attach_data_available(*command_reader_, waitset);
  for (CalibrationChannel& channel : channels_) attach_data_available(channel.reader(), waitset);
  waitset.attach_condition(drain_and_exit_);
  waitset.attach_condition(reload_.ready());
  if (!pool_.empty()) waitset.attach_condition(worker_done_);

  PublishCadence cadence(config_.skeleton_rate_hz, config_.status_period_s, Clock::now());
  publish_status(config_.status_period_s);
  bool calibration_news = false;  // of serve_workers(), for the next status
  while (!drain_and_exit_.get_trigger_value()) {
    wait_until(waitset, cadence.next());
    // Reset before serve_workers() looks: a worker done after this wakes the next wait.
    if (!pool_.empty()) worker_done_.set_trigger_value(false);
    apply_reload();
    if (inputs_.take_turn(cadence.next()).bounded) ++overloaded_turns_;
    publish_batches_without_workers();
    bool status_changed = std::exchange(calibration_news, false);
    status_changed = handle_commands() || status_changed;
    status_changed = calibration_.adopt() || status_changed;
    log_news();
    const auto now = Clock::now();
    if (cadence.frame_due(now)) status_changed = publish_skeletons(steady_ns(), false) || status_changed;
    if (const auto since_last = cadence.status_due(now, status_changed)) publish_status(*since_last);
    // Last: the samples of this turn go to the workers that are idle, and the ingest thread waits again.
    calibration_news = serve_workers();
  }
  drain(cadence);
}

void Daemon::drain(const PublishCadence& cadence) {
  // Whatever the readers hold when stop arrives is still processed and published.
  std::size_t drained = 0;
  while (const std::size_t n = inputs_.take_turn(Clock::time_point::max()).taken) {
    drained += n;
    publish_batches_without_workers();
    pool_.hand_off_all();
  }
  pool_.hand_off_all();  // what a busy worker was not handed in the loop
  pool_.wait_idle();
  log_news();
  publish_skeletons(steady_ns(), true);
  publish_status(cadence.since_status(Clock::now()));
  spdlog::info("drained {} samples at exit; {} publish failures", drained,
               publish_failures_.load() + calibration_.publish_failures());
  // One deadline for every writer (docs/daemon.md: a stop waits 2 s at most for acknowledgements).
  const auto deadline = Clock::now() + std::chrono::seconds(2);
  writers_.wait_for_acknowledgments(deadline);
  dds::acknowledged_by(*status_writer_, deadline);
  for (CalibrationChannel& channel : channels_) dds::acknowledged_by(channel.writer(), deadline);
}

void Daemon::apply_reload() {
  const std::optional<ServerConfig> loaded = reload_.take();
  if (!loaded) return;
  pool_.wait_idle();                  // the banks read config_ as they filter
  take_reloadable(config_, *loaded);  // in place: the banks keep pointing at config_'s segments
  for (ActorPipeline& actor : actors_) {
    for (const std::string& segment : actor.bank().reconfigure(config_)) {
      spdlog::info("reload: {}segment {}: new filter parameters, its filter starts again",
                   whose(actor.name(), actors_.size()), escaped(segment));
    }
  }
}

void Daemon::route(std::string_view id, std::uint32_t seq, const filters::ImuSample& sample) {
  const auto owner = actor_of_sensor_.find(id);
  if (owner == actor_of_sensor_.end()) {
    // mocap/imu's filter passes configured sensors only; mocap/imu_batch's passes any valid id.
    record_unconfigured(unknown_, id);
    return;
  }
  if (pool_.empty()) {
    actors_[owner->second].filter(id, seq, sample);
    return;
  }
  pool_.route(owner->second % pool_.size(), {owner->second, owner->first, seq, sample});
}

void Daemon::work(std::size_t worker, std::span<const RoutedSample> handed) {
  for (const RoutedSample& s : handed) actors_[s.actor].filter(s.sensor_id, s.seq, s.sample);
  for_actors_of(worker, [this](std::size_t a) { actors_[a].publish_segment_batch(); });
}

void Daemon::publish_batches_without_workers() {
  if (!pool_.empty()) return;  // each worker publishes its actors' batches
  for (ActorPipeline& actor : actors_) actor.publish_segment_batch();
}

void Daemon::log_news() {
  for (const auto& line : unknown_.take_news(std::chrono::steady_clock::now())) spdlog::warn("{}", line);
}

bool Daemon::handle_commands() {
  bool any = false;
  dds::take_available<mocap::Command>(
      *command_reader_, [&](const mocap::Command& command, const fdds::SampleInfo& info) {
        const ReceivedCommand in = received(command, info);
        const auto result = commands_.handle(in.request);
        if (!result) return;
        any = true;
        spdlog::info("command {} ({}) from writer {}{}: {}", command.id(), static_cast<int>(command.kind()),
                     in.request.sender,
                     certificate_subject(in, participant_, config_.transport.security.enabled), *result);
      });
  return any;
}

bool Daemon::publish_skeletons(std::int64_t now_ns, bool force) {
  bool calibration_changed = false;
  for (std::size_t a = 0; a < actors_.size(); ++a) {
    if (!pool_.empty() && !pool_.idle(a % pool_.size())) {
      frame_owed_[a % pool_.size()] = true;  // the others' frames do not wait for it
      continue;
    }
    calibration_changed = publish_skeleton(a, now_ns, force) || calibration_changed;
  }
  return calibration_changed;
}

bool Daemon::publish_skeleton(std::size_t actor, std::int64_t now_ns, bool force) {
  const auto frame = actors_[actor].bank().frame(now_ns);
  const CalibrationCoordinator::Observed observed = calibration_.observe(actor);
  if (observed.outcome) commands_.calibration_ended(actor, *observed.outcome);
  actors_[actor].publish_skeleton(frame, force || observed.changed);
  return observed.changed;
}

bool Daemon::serve_workers() {
  bool calibration_changed = false;
  for (std::size_t w = 0; w < pool_.size(); ++w) {
    if (!pool_.idle(w)) continue;
    if (frame_owed_[w]) {
      frame_owed_[w] = false;
      for_actors_of(w, [&](std::size_t a) {
        calibration_changed = publish_skeleton(a, steady_ns(), false) || calibration_changed;
      });
    }
    pool_.hand_off(w);
  }
  return calibration_changed;
}

void Daemon::publish_status(double period_s) {
  pool_.wait_idle();  // it reads every filter's counters
  const auto readers = writers_.matched_readers();
  StatusInputs in{.server = config_.name,
                  .wall_ns = wall_ns(),
                  .now_ns = steady_ns(),
                  .unknown = unknown_.counts(),
                  .samples_lost = inputs_.samples_lost(),
                  .samples_rejected = inputs_.samples_rejected(),
                  .overloaded_turns = overloaded_turns_,
                  .segment_readers = readers.segment,
                  .segment_batch_readers = readers.batch,
                  .skeleton_readers = readers.skeleton,
                  .actors = {},
                  .last_command_id = commands_.last_id(),
                  .last_command_result = commands_.last_result(),
                  .recording = commands_.recording(),
                  .take = commands_.take()};
  for (std::size_t a = 0; a < actors_.size(); ++a) {
    const FilterBank& bank = actors_[a].bank();
    in.actors.push_back({&actors_[a].name(), &bank, calibration_.phase(a), calibration_.message(a),
                         rates_[a].measure(bank, period_s)});
  }
  mocap::ServerStatus status = make_status(in);
  if (!status_writer_->write(&status)) ++publish_failures_;
}

}  // namespace mocap::server
