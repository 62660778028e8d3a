// SPDX-License-Identifier: MIT
#include "daemon.hpp"

#include <fastrtps/rtps/common/Guid.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "CommandPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "conversions.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/calibration_file.hpp"
#include "mocap/server/config_reload.hpp"
#include "mocap/text/names.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;
using text::escaped;
using text::name_problem;

static_assert(kMaxActors == mocap::ACTORS_LENGTH && kMaxSegmentsPerActor == mocap::SEGMENTS_LENGTH &&
                  kMaxSensors == mocap::SENSORS_LENGTH,
              "config.hpp's bounds are the wire's");

namespace {

/// Samples per ingest turn at most: at 1 kHz × 17 sensors, about 0.1 s of input.
constexpr std::size_t kIngestBatch = 2048;
/// Samples taken between two looks at the clock in an ingest turn, which also ends when the next frame or
/// status is due: a count alone does not keep their pace when each sample costs more (a loaded machine, a
/// sanitizer build, many readers): 2048 samples took a second under ASan beside other tests, and frames
/// came at 1 Hz. 64 samples are a few hundred microseconds in a normal build.
constexpr std::size_t kIngestChunk = 64;
/// Samples a worker's buffers hold: a turn's and a batch's more. A worker a whole buffer behind makes the
/// ingest thread wait for it (ingest()) rather than allocate.
constexpr std::size_t kWorkerBuffer = 2 * kIngestBatch;
/// Commands remembered to ignore a repeat of.
constexpr std::size_t kRecentCommands = 64;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Names the calling thread (top, perf and /proc/PID/task show it): at most 15 bytes.
void name_this_thread(const std::string& name) {
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::vector<std::string> sensor_ids(const ServerConfig& config) {
  std::vector<std::string> ids;
  for (const auto& actor : config.actors) {
    for (const auto& segment : actor.skeleton.segments) ids.push_back(segment.sensor);
  }
  return ids;
}

/// Readers of mocap/imu hold every configured sensor, whatever the configuration's max_instances says.
dds::QosSpec imu_reader_qos(const ServerConfig& config, dds::QosSpec qos) {
  qos.max_instances = std::max(qos.max_instances, static_cast<int>(sensor_ids(config).size()));
  return qos;
}

/// A daemon of a hot-standby pair announces its participant with its liveliness lease, so that readers
/// drop it that soon after it dies (TransportSpec::lease_s says why the writers' lease is not enough).
dds::TransportSpec daemon_transport(const ServerConfig& config) {
  dds::TransportSpec transport = config.transport;
  if (config.ownership_strength) transport.lease_s = config.liveliness_lease_s;
  return transport;
}

eprosima::fastrtps::rtps::GUID_t writer_of(const fdds::SampleInfo& info) {
  eprosima::fastrtps::rtps::GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, info.publication_handle);
  return guid;
}

std::string to_text(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::ostringstream out;
  out << guid;
  return out.str();
}

std::uint32_t matched_readers(fdds::DataWriter& writer) {
  fdds::PublicationMatchedStatus status;
  writer.get_publication_matched_status(status);
  return static_cast<std::uint32_t>(std::max(0, status.current_count));
}

}  // namespace

Daemon::Actor::Actor(const ServerConfig& config, std::size_t index)
    : name(config.actors[index].skeleton.name),
      bank(config, index),
      calibrator(config.actors[index].skeleton, config.actors[index].calibration),
      calibration_path(server::calibration_path(config, config.actors[index])),
      accepted_at_last_status(bank.size(), 0),
      rejection_logged(bank.size(), false),
      last_skeleton(bank.size(), {~std::uint64_t{0}, Health::kInitialising}),
      in_changed(bank.size(), false),
      segment_per_sample(config.actors[index].skeleton.segment_per_sample) {
  for (std::size_t i = 0; i < bank.size(); ++i)
    segment_wire.push_back(to_wire(bank.estimate(i, steady_ns()), name));
  skeleton_wire.actor(name);
  skeleton_wire.segments() = segment_wire;
  batch_wire.actor(name);
  changed.reserve(bank.size());
  batch_wire.segments().reserve(bank.size());  // a batch's copies allocate nothing after this
}

Daemon::Daemon(const ServerConfig& config, std::function<void()> on_fatal)
    : config_(config),
      on_fatal_(std::move(on_fatal)),
      sensor_filter_(sensor_ids(config_), unknown_),
      participant_(config_.domain, daemon_transport(config_), config_.name),
      imu_reader_(participant_.make_filtered_reader<mocap::ImuSamplePubSubType>(
          dds::kImuTopic, imu_reader_qos(config_, config_.topics.imu), SensorFilter::kClassName,
          sensor_filter_)),
      imu_batch_reader_(
          participant_.make_reader<mocap::ImuBatchPubSubType>(dds::kImuBatchTopic, config_.topics.imu_batch)),
      segment_writer_(participant_.make_writer<mocap::SegmentStatePubSubType>(
          dds::kSegmentTopic, config_.topics.segment, &segment_matches_)),
      segment_batch_writer_(participant_.make_writer<mocap::SegmentBatchPubSubType>(
          dds::kSegmentBatchTopic, config_.topics.segments, &segment_batch_matches_)),
      skeleton_writer_(participant_.make_writer<mocap::SkeletonFramePubSubType>(
          dds::kSkeletonTopic, config_.topics.skeleton, &skeleton_matches_)),
      status_writer_(
          participant_.make_writer<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config_.topics.status)),
      command_reader_(
          participant_.make_reader<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command)),
      ros2_input_(participant_, config_) {
  for (std::size_t i = 0; i < config_.actors.size(); ++i) {
    Actor& actor = actors_.emplace_back(config_, i);
    for (const auto& segment : config_.actors[i].skeleton.segments) actor_of_sensor_[segment.sensor] = &actor;
    if (config_.ownership_strength) {
      actor.calibration_channel.emplace(participant_, config_.name, actor.name, *config_.ownership_strength);
    }
    load_calibration_file(actor);
  }
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(config_.workers), actors_.size());
  for (std::size_t w = 0; w < workers; ++w) workers_.emplace_back(w + 1);
  for (std::size_t i = 0; i < actors_.size() && workers > 0; ++i) {
    Worker& worker = workers_[i % workers];
    actors_[i].worker = &worker;
    worker.actors.push_back(&actors_[i]);
  }
}

Daemon::Worker::Worker(std::size_t worker_number) : number(worker_number) {
  routed.reserve(kWorkerBuffer);
  handed.reserve(kWorkerBuffer);
}

std::string Daemon::whose(const Actor& actor) const {
  return config_.actors.size() > 1 ? "actor '" + actor.name + "': " : "";
}

void Daemon::load_calibration_file(Actor& actor) {
  const std::string prefix = whose(actor);
  try {
    const auto calibration = load_calibration(actor.calibration_path);
    if (!calibration) {
      actor.calibration_message = "not calibrated (no " + actor.calibration_path.string() + ")";
      spdlog::info("{}{}", prefix, actor.calibration_message);
      return;
    }
    actor.bank.set_calibration(*calibration);
    std::size_t applied = 0;
    for (std::size_t i = 0; i < actor.bank.size(); ++i) applied += actor.bank.calibrated(i) ? 1 : 0;
    actor.calibration_message = "loaded " + std::to_string(applied) + " of " +
                                std::to_string(actor.bank.size()) + " mountings (" +
                                escaped(calibration->pose) + ") from " + actor.calibration_path.string();
    spdlog::info("{}{}", prefix, actor.calibration_message);
    // A standby that starts later takes this from the topic's history (transient_local).
    if (actor.calibration_channel && !actor.calibration_channel->publish(actor.bank.calibration()))
      ++publish_failures_;
  } catch (const ConfigErrors& e) {
    // A broken calibration file must not keep the server down: it runs uncalibrated and says why.
    for (const auto& error : e.errors()) spdlog::error("{}{}", prefix, error.text());
    actor.calibration_message = "not calibrated: " + e.errors().front().text();
  }
}

std::string Daemon::save_calibration_file(Actor& actor) {
  try {
    save_calibration(actor.calibration_path, actor.bank.calibration());
    spdlog::info("{}calibration saved to {}", whose(actor), actor.calibration_path.string());
    return {};
  } catch (const std::exception& e) {
    spdlog::error("{}calibration not saved: {}", whose(actor), e.what());
    return e.what();
  }
}

std::string Daemon::apply_calibration(Actor& actor, const Calibration& calibration) {
  actor.bank.set_calibration(calibration);
  if (actor.calibration_channel && !actor.calibration_channel->publish(actor.bank.calibration()))
    ++publish_failures_;
  return save_calibration_file(actor);
}

bool Daemon::adopt_calibrations() {
  bool any = false;
  for (Actor& actor : actors_) {
    if (!actor.calibration_channel) continue;
    std::vector<std::string> problems;
    const auto received = actor.calibration_channel->take(problems);
    for (const auto& problem : problems) spdlog::warn("{}{}", whose(actor), problem);
    if (!received.empty()) wait_for_workers();
    for (const auto& stronger : received) {
      if (actor.calibrator.active()) actor.adopted_during_calibration = true;
      const std::string error = apply_calibration(actor, stronger.calibration);
      actor.calibration_message =
          "calibration of " + stronger.server + " (strength " + std::to_string(stronger.strength) + ", " +
          escaped(stronger.calibration.pose) + ") adopted" + (error.empty() ? "" : "; not saved: " + error);
      spdlog::info("{}{}", whose(actor), actor.calibration_message);
    }
    any = any || !received.empty();
  }
  return any;
}

CalibrationPhase Daemon::calibration_phase(const Actor& actor) {
  const CalibrationPhase phase = actor.calibrator.phase();
  if (phase != CalibrationPhase::kNone && phase != CalibrationPhase::kDone) return phase;
  return actor.bank.all_calibrated() ? CalibrationPhase::kDone : CalibrationPhase::kNone;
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

void Daemon::ingest_loop() {
  name_this_thread("mocapd-ingest");
  // No exception may leave the thread (it would end the process without a word): log it, report it.
  try {
    start_workers();
    run();
  } catch (const std::exception& e) {
    spdlog::critical("ingest stopped: {}", e.what());
    failed_.store(true);
  } catch (...) {
    spdlog::critical("ingest stopped: unknown exception");
    failed_.store(true);
  }
  stop_workers();
  if (failed_.load() && on_fatal_) on_fatal_();
}

void Daemon::start_workers() {
  for (Worker& worker : workers_) worker.thread = std::thread([this, &worker] { worker_loop(worker); });
  if (!workers_.empty()) spdlog::info("{} workers filter the {} actors", workers_.size(), actors_.size());
}

void Daemon::stop_workers() {
  for (Worker& worker : workers_) {
    if (!worker.thread.joinable()) continue;
    {
      const std::lock_guard lock(worker.mutex);
      worker.stopping = true;
    }
    worker.changed.notify_all();
    worker.thread.join();
  }
}

void Daemon::worker_loop(Worker& worker) {
  // As ingest_loop: no exception leaves the thread. The worker then says it is idle for good, so that the
  // ingest thread never waits for it (and drops what it routes to it).
  std::string error;
  try {
    work(worker);
    return;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown exception";
  }
  spdlog::critical("worker {} stopped: {}", worker.number, error);
  {
    const std::lock_guard lock(worker.mutex);
    worker.failed = true;
    worker.busy = false;
    worker.handed.clear();
  }
  worker.changed.notify_all();
  failed_.store(true);
  worker_done_.set_trigger_value(true);
  if (on_fatal_) on_fatal_();
}

void Daemon::work(Worker& worker) {
  name_this_thread("mocapd-worker" + std::to_string(worker.number));
  std::unique_lock lock(worker.mutex);
  while (true) {
    worker.changed.wait(lock, [&] { return worker.busy || worker.stopping; });
    if (!worker.busy) return;  // stopping, and everything handed is done
    lock.unlock();
    for (const RoutedSample& routed : worker.handed)
      filter(*routed.actor, routed.sensor_id, routed.seq, routed.sample);
    for (Actor* actor : worker.actors) publish_segment_batch(*actor);
    lock.lock();
    worker.handed.clear();
    worker.busy = false;
    worker.changed.notify_all();
    worker_done_.set_trigger_value(true);
  }
}

bool Daemon::idle(Worker& worker) {
  const std::lock_guard lock(worker.mutex);
  return !worker.busy;
}

void Daemon::hand_off(Worker& worker) {
  std::unique_lock lock(worker.mutex);
  worker.changed.wait(lock, [&] { return !worker.busy; });
  if (worker.failed) {
    worker.routed.clear();
    return;
  }
  if (worker.routed.empty()) return;
  worker.routed.swap(worker.handed);
  worker.busy = true;
  lock.unlock();
  worker.changed.notify_all();
}

void Daemon::wait_for_workers() {
  for (Worker& worker : workers_) {
    std::unique_lock lock(worker.mutex);
    worker.changed.wait(lock, [&] { return !worker.busy; });
  }
}

bool Daemon::serve_workers() {
  bool calibration_changed = false;
  for (Worker& worker : workers_) {
    if (!idle(worker)) continue;
    if (worker.skeleton_owed) {
      worker.skeleton_owed = false;
      for (Actor* actor : worker.actors)
        calibration_changed = publish_skeleton(*actor, steady_ns(), false) || calibration_changed;
    }
    hand_off(worker);
  }
  if (calibration_changed) report_calibration_command();
  return calibration_changed;
}

void Daemon::reload(const ServerConfig& config) {
  {
    const std::lock_guard lock(reload_mutex_);
    pending_reload_ = config;
  }
  reload_ready_.set_trigger_value(true);
}

void Daemon::apply_reload() {
  std::optional<ServerConfig> loaded;
  {
    const std::lock_guard lock(reload_mutex_);
    loaded.swap(pending_reload_);
    reload_ready_.set_trigger_value(false);
  }
  if (!loaded) return;
  wait_for_workers();                 // the banks read config_ as they filter
  take_reloadable(config_, *loaded);  // in place: the banks keep pointing at config_'s segments
  for (Actor& actor : actors_) {
    for (const std::string& segment : actor.bank.reconfigure(config_)) {
      spdlog::info("reload: {}segment {}: new filter parameters, its filter starts again", whose(actor),
                   escaped(segment));
    }
  }
}

void Daemon::run() {
  fdds::WaitSet waitset;
  auto& data_condition = imu_reader_->get_statuscondition();
  data_condition.set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(data_condition);
  auto& batch_condition = imu_batch_reader_->get_statuscondition();
  batch_condition.set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(batch_condition);
  auto& command_condition = command_reader_->get_statuscondition();
  command_condition.set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(command_condition);
  ros2_input_.attach(waitset);
  for (Actor& actor : actors_) {
    if (!actor.calibration_channel) continue;
    auto& condition = actor.calibration_channel->reader().get_statuscondition();
    condition.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(condition);
  }
  waitset.attach_condition(drain_and_exit_);
  waitset.attach_condition(reload_ready_);
  if (!workers_.empty()) waitset.attach_condition(worker_done_);

  const auto skeleton_period = std::chrono::nanoseconds(std::llround(1e9 / config_.skeleton_rate_hz));
  const auto status_period = std::chrono::nanoseconds(std::llround(config_.status_period_s * 1e9));
  auto next_skeleton = Clock::now() + skeleton_period;
  auto next_status = Clock::now() + status_period;
  auto last_status = Clock::now();
  publish_status(config_.status_period_s);
  bool calibration_news = false;  // of serve_workers(), for the next status
  while (!drain_and_exit_.get_trigger_value()) {
    const auto next = std::min(next_skeleton, next_status);
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(next - Clock::now());
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(
                             0, static_cast<uint32_t>(std::max<std::int64_t>(
                                    0, std::min<std::int64_t>(wait.count(), 999'999'999)))));
    // Reset before serve_workers() looks: a worker done after this wakes the next wait.
    if (!workers_.empty()) worker_done_.set_trigger_value(false);
    apply_reload();
    if (ingest_turn(std::min(next_skeleton, next_status)).bounded) ++overloaded_turns_;
    if (workers_.empty()) publish_segment_batches();  // else each worker publishes its actors' batches
    bool status_changed = std::exchange(calibration_news, false);
    status_changed = handle_commands() || status_changed;
    status_changed = adopt_calibrations() || status_changed;
    log_news();
    const auto now = Clock::now();
    if (now >= next_skeleton) {
      status_changed = publish_skeletons(steady_ns(), false) || status_changed;
      next_skeleton = now + skeleton_period;
    }
    if (now >= next_status || status_changed) {
      publish_status(std::chrono::duration<double>(now - last_status).count());
      last_status = now;
      next_status = now + status_period;
    }
    // Last: the samples of this turn go to the workers that are idle, and the ingest thread waits again.
    calibration_news = serve_workers();
  }
  // Whatever the readers hold when stop arrives is still processed and published.
  std::size_t drained = 0;
  while (const std::size_t n = ingest_turn(Clock::time_point::max()).taken) {
    drained += n;
    if (workers_.empty()) publish_segment_batches();
    for (Worker& worker : workers_) hand_off(worker);
  }
  for (Worker& worker : workers_) hand_off(worker);  // what a busy worker was not handed in the loop
  wait_for_workers();
  log_news();
  publish_skeletons(steady_ns(), true);
  publish_status(std::chrono::duration<double>(Clock::now() - last_status).count());
  spdlog::info("drained {} samples at exit; {} publish failures", drained, publish_failures_.load());
  for (auto* writer : {segment_writer_, segment_batch_writer_, skeleton_writer_, status_writer_}) {
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
  for (Actor& actor : actors_) {
    if (actor.calibration_channel)
      actor.calibration_channel->writer().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
}

Daemon::IngestTurn Daemon::ingest_turn(Clock::time_point deadline) {
  const auto on_ros2 = [this](const std::string& sensor, std::uint32_t seq,
                              const filters::ImuSample& sample) { ingest(sensor, seq, sample); };
  IngestTurn turn;
  while (true) {
    const std::size_t chunk = std::min(kIngestChunk, kIngestBatch - turn.taken);
    std::size_t taken = dds::take_available<mocap::ImuSample>(
        *imu_reader_,
        [this](const mocap::ImuSample& wire, const auto& /*info*/) {
          ingest(view(wire.sensor_id()), wire.seq(), from_wire(wire));
        },
        chunk);
    // A batch is taken whole, one message at a time: its samples may fill the chunk and more. A message
    // counts one sample at least, so that a flood of empty (or invalid) batches still ends the turn.
    while (taken < chunk) {
      std::size_t samples = 0;
      const std::size_t messages = dds::take_available<mocap::ImuBatch>(
          *imu_batch_reader_,
          [&](const mocap::ImuBatch& batch, const auto& /*info*/) {
            samples = batch.samples().size();
            for (const auto& s : batch.samples()) ingest(view(s.sensor_id()), s.seq(), from_wire(s));
          },
          1);
      if (messages == 0) break;
      taken += std::max<std::size_t>(samples, 1);
    }
    if (taken < chunk) taken += ros2_input_.take(on_ros2, chunk - taken);
    turn.taken += taken;
    if (taken < chunk) return turn;  // every reader is empty
    // >=: a batch may take the turn past kIngestBatch; the next chunk is not computed from it.
    if (turn.taken >= kIngestBatch || Clock::now() >= deadline) {
      turn.bounded = true;
      return turn;
    }
  }
}

void Daemon::ingest(std::string_view id, std::uint32_t seq, const filters::ImuSample& sample) {
  const auto owner = actor_of_sensor_.find(id);
  if (owner == actor_of_sensor_.end()) {
    // mocap/imu's filter passes configured sensors only; an ImuBatch's samples arrive unfiltered.
    record_unconfigured(unknown_, id);
    return;
  }
  Actor& actor = *owner->second;
  if (actor.worker == nullptr) {
    filter(actor, id, seq, sample);
    return;
  }
  Worker& worker = *actor.worker;
  // A whole buffer behind: the ingest thread waits for the worker rather than grow the buffer.
  if (worker.routed.size() == worker.routed.capacity()) hand_off(worker);
  worker.routed.push_back({&actor, owner->first, seq, sample});
}

void Daemon::filter(Actor& actor, std::string_view id, std::uint32_t seq, const filters::ImuSample& sample) {
  const std::int64_t now = steady_ns();
  const PushResult r = actor.bank.push(id, seq, sample, now);
  const std::size_t segment = *r.segment;  // the actor has the sensor
  if (!accepted(r.verdict)) {
    const auto level = actor.rejection_logged[segment] ? spdlog::level::debug : spdlog::level::warn;
    actor.rejection_logged[segment] = true;
    spdlog::log(level, "sensor '{}': sample rejected ({}): {}", escaped(id), to_string(r.verdict),
                actor.bank.ingest(segment).last_error());
    return;
  }
  if (r.verdict == Verdict::kAcceptedAfterGap) {
    spdlog::warn("sensor '{}': back after a silence longer than ingest.dt_max_s, filter restarted",
                 escaped(id));
  } else if (r.verdict == Verdict::kAcceptedAfterClockReset) {
    spdlog::warn(
        "sensor '{}': its clock jumped (a reboot?); followed again after {} consistent samples, "
        "filter restarted",
        escaped(id), kResyncRun);
  }
  mocap::SegmentState& state = actor.segment_wire[segment];
  fill_wire(state, actor.bank.estimate(segment, now));
  if (!actor.in_changed[segment]) {
    actor.in_changed[segment] = true;
    actor.changed.push_back(segment);
  }
  if (actor.segment_per_sample && !write_shared(*segment_writer_, segment_write_mutex_, &state))
    ++publish_failures_;
}

void Daemon::log_news() {
  for (const auto& line : unknown_.take_news(std::chrono::steady_clock::now())) spdlog::warn("{}", line);
}

bool Daemon::handle_commands() {
  bool any = false;
  dds::take_available<mocap::Command>(
      *command_reader_, [&](const mocap::Command& command, const fdds::SampleInfo& info) {
        if (command.server() != config_.name) return;
        const auto writer = writer_of(info);
        const std::string sender = to_text(writer);
        const std::pair<std::string, std::uint32_t> key{sender, command.id()};
        if (std::find(recent_commands_.begin(), recent_commands_.end(), key) != recent_commands_.end())
          return;
        recent_commands_.push_back(key);
        if (recent_commands_.size() > kRecentCommands) recent_commands_.pop_front();
        any = true;
        last_command_id_ = command.id();
        last_command_result_ = execute(command);
        // With security, also who holds the writer's participant's certificate (as its identity token
        // announced it); only a participant whose permissions grant mocap/v2/command gets this far.
        std::string subject;
        if (config_.transport.security.enabled) {
          const std::string announced = participant_.peer_subject(writer);
          subject = announced.empty() ? ", certificate subject unknown"
                                      : ", certificate subject '" + escaped(announced, 512) + "'";
        }
        spdlog::info("command {} ({}) from writer {}{}: {}", command.id(), static_cast<int>(command.kind()),
                     sender, subject, last_command_result_);
      });
  return any;
}

std::vector<Daemon::Actor*> Daemon::addressed(std::string_view name) {
  std::vector<Actor*> out;
  for (Actor& actor : actors_) {
    if (name.empty() || actor.name == name) out.push_back(&actor);
  }
  return out;
}

std::string Daemon::execute(const mocap::Command& command) {
  const std::string_view name(command.actor().c_str(), command.actor().size());
  const std::string_view argument(command.argument().c_str(), command.argument().size());
  const std::vector<Actor*> targets = addressed(name);
  if (targets.empty()) return "rejected: no actor '" + escaped(name) + "'";
  if (!argument.empty()) {
    if (const auto problem = name_problem(argument, mocap::NAME_LENGTH)) {
      return "rejected: argument '" + escaped(argument) + "': " + *problem;
    }
  }
  wait_for_workers();
  switch (command.kind()) {
    case mocap::COMMAND_CALIBRATE_POSE: {
      std::string rejected;
      for (Actor& actor : actors_) actor.in_calibration_command = false;
      for (Actor* actor : targets) {
        actor->bank.frame(steady_ns());
        if (const auto error = actor->calibrator.start(argument, actor->bank.frame_stamp_ns())) {
          rejected += (rejected.empty() ? "" : "; ") + whose(*actor) + *error;
          continue;
        }
        actor->in_calibration_command = true;
        actor->calibration_outcome.reset();
        actor->adopted_during_calibration = false;
      }
      calibration_command_id_ = command.id();
      return rejected.empty() ? "accepted" : "rejected: " + rejected;
    }
    case mocap::COMMAND_RESET_HEADING: {
      std::string not_saved;
      for (Actor* actor : targets) {
        actor->bank.reset_heading();
        const Calibration turned =
            actor->bank.calibration();  // a copy: apply_calibration sets the bank's own
        if (const std::string error = apply_calibration(*actor, turned); !error.empty())
          not_saved += (not_saved.empty() ? "" : "; ") + whose(*actor) + error;
      }
      return not_saved.empty() ? "done" : "not saved: " + not_saved;
    }
    case mocap::COMMAND_RECORD_START:
      if (argument.empty()) return "rejected: a take needs a name";
      recording_ = true;
      take_ = argument;
      return "done";
    case mocap::COMMAND_RECORD_STOP:
      if (!recording_) return "rejected: no take is being recorded";
      recording_ = false;
      return "done";
  }
  return "rejected: unknown command kind " + std::to_string(static_cast<int>(command.kind()));
}

bool Daemon::observe_calibration(Actor& actor) {
  if (!actor.calibrator.active()) return false;
  PoseCalibrator& calibrator = actor.calibrator;
  const bool changed = calibrator.observe(actor.bank.frame_stamp_ns(), actor.bank.frame_sensors());
  const bool finished = changed && !calibrator.active();
  if (finished && calibrator.phase() == CalibrationPhase::kDone && actor.adopted_during_calibration) {
    // Both daemons of a pair calibrated: the stronger one's result is the pair's, and is in force.
    spdlog::info("{}{}; the stronger daemon's calibration, adopted meanwhile, stays in force", whose(actor),
                 calibrator.message());
    actor.calibration_outcome = "done (the stronger daemon's)";
  } else if (finished && calibrator.phase() == CalibrationPhase::kDone) {
    actor.calibration_message = calibrator.message();
    const std::string error = apply_calibration(actor, calibrator.result());
    spdlog::info("{}{}: heading {:.1f} deg", whose(actor), calibrator.message(),
                 calibrator.result().heading_rad * 180.0 / std::numbers::pi);
    actor.calibration_outcome = error.empty() ? "done" : "not saved: " + error;
  } else if (finished) {
    spdlog::warn("{}calibration failed: {}", whose(actor), calibrator.message());
    actor.calibration_outcome = "failed: " + calibrator.message();
  } else if (changed) {
    spdlog::info("{}calibration: {}", whose(actor), calibrator.message());
  }
  return changed;
}

void Daemon::report_calibration_command() {
  if (last_command_id_ != calibration_command_id_) return;  // a later command's result stands
  std::vector<const Actor*> addressed;
  for (const Actor& actor : actors_) {
    if (!actor.in_calibration_command) continue;
    if (!actor.calibration_outcome) return;  // still calibrating
    addressed.push_back(&actor);
  }
  if (addressed.empty()) return;
  if (addressed.size() == 1) {
    last_command_result_ = *addressed.front()->calibration_outcome;
  } else {
    // The worst outcome leads (mocap-command's exit code reads it), then each actor's.
    const auto any = [&](std::string_view start) {
      return std::any_of(addressed.begin(), addressed.end(),
                         [&](const Actor* a) { return a->calibration_outcome->starts_with(start); });
    };
    std::string each;
    for (const Actor* a : addressed) each += (each.empty() ? "" : "; ") + whose(*a) + *a->calibration_outcome;
    last_command_result_ = any("failed")      ? "failed: " + each
                           : any("not saved") ? "not saved: " + each
                                              : "done";
  }
  for (Actor& actor : actors_) actor.in_calibration_command = false;  // reported once
}

void Daemon::publish_segment_batches() {
  for (Actor& actor : actors_) publish_segment_batch(actor);
}

void Daemon::publish_segment_batch(Actor& actor) {
  if (actor.changed.empty()) return;
  auto& segments = actor.batch_wire.segments();
  segments.clear();
  for (const std::size_t i : actor.changed) {
    segments.push_back(actor.segment_wire[i]);
    actor.in_changed[i] = false;
  }
  actor.changed.clear();
  actor.batch_wire.batch(actor.batch_wire.batch() + 1);
  if (!write_shared(*segment_batch_writer_, segment_batch_write_mutex_, &actor.batch_wire))
    ++publish_failures_;
}

bool Daemon::write_shared(fdds::DataWriter& writer, std::mutex& mutex, void* sample) {
  const std::lock_guard lock(mutex);
  return writer.write(sample);
}

bool Daemon::publish_skeletons(std::int64_t now_ns, bool force) {
  bool calibration_changed = false;
  for (Actor& actor : actors_) {
    if (actor.worker != nullptr && !idle(*actor.worker)) {
      actor.worker->skeleton_owed = true;  // the others' frames do not wait for it
      continue;
    }
    calibration_changed = publish_skeleton(actor, now_ns, force) || calibration_changed;
  }
  if (calibration_changed) report_calibration_command();
  return calibration_changed;
}

bool Daemon::publish_skeleton(Actor& actor, std::int64_t now_ns, bool force) {
  const auto frame_estimates = actor.bank.frame(now_ns);
  const bool calibration_changed = observe_calibration(actor);
  // An unchanged skeleton is not sent again: a late joiner gets the last one from TRANSIENT_LOCAL.
  bool changed = force || calibration_changed;
  for (std::size_t i = 0; i < actor.bank.size(); ++i) {
    const std::pair<std::uint64_t, Health> mark{frame_estimates[i].accepted + frame_estimates[i].rejected,
                                                frame_estimates[i].health};
    changed = changed || mark != actor.last_skeleton[i];
    actor.last_skeleton[i] = mark;
  }
  if (!changed) return calibration_changed;
  mocap::SkeletonFrame& wire = actor.skeleton_wire;
  for (std::size_t i = 0; i < frame_estimates.size(); ++i) fill_wire(wire.segments()[i], frame_estimates[i]);
  wire.stamp_ns(actor.bank.frame_stamp_ns());
  wire.frame(wire.frame() + 1);
  if (!skeleton_writer_->write(&wire)) ++publish_failures_;
  return calibration_changed;
}

void Daemon::publish_status(double period_s) {
  wait_for_workers();  // it reads every filter's counters
  mocap::ServerStatus status;
  status.server(config_.name);
  status.wall_ns(wall_ns());
  const auto unknown = unknown_.counts();
  status.unknown_sensor_samples(unknown.samples);
  status.last_unknown_sensor(unknown.last);
  status.unknown_sensors_forgotten(unknown.forgotten);
  status.invalid_samples(unknown.invalid);
  fdds::SampleLostStatus lost;
  imu_reader_->get_sample_lost_status(lost);
  fdds::SampleLostStatus batch_lost;
  imu_batch_reader_->get_sample_lost_status(batch_lost);
  status.samples_lost(static_cast<std::uint64_t>(lost.total_count) +
                      static_cast<std::uint64_t>(batch_lost.total_count) + ros2_input_.samples_lost());
  fdds::SampleRejectedStatus rejected;
  imu_reader_->get_sample_rejected_status(rejected);
  fdds::SampleRejectedStatus batch_rejected;
  imu_batch_reader_->get_sample_rejected_status(batch_rejected);
  status.samples_rejected(static_cast<std::uint64_t>(rejected.total_count) +
                          static_cast<std::uint64_t>(batch_rejected.total_count));
  status.overloaded_turns(overloaded_turns_);
  status.segment_readers(matched_readers(*segment_writer_));
  status.segment_batch_readers(matched_readers(*segment_batch_writer_));
  status.skeleton_readers(matched_readers(*skeleton_writer_));
  for (const Actor& actor : actors_) {
    mocap::ActorStatus wire;
    wire.actor(actor.name);
    wire.calibration(to_wire(calibration_phase(actor)));
    const bool calibrating =
        actor.calibrator.active() || actor.calibrator.phase() == CalibrationPhase::kFailed;
    wire.calibration_message(calibrating ? actor.calibrator.message() : actor.calibration_message);
    status.actors().push_back(wire);
  }
  status.last_command_id(last_command_id_);
  status.last_command_result(last_command_result_);
  status.recording(recording_);
  status.take(take_);
  const std::int64_t now = steady_ns();
  for (Actor& actor : actors_) {
    const FilterBank& bank = actor.bank;
    for (std::size_t i = 0; i < bank.size(); ++i) {
      const auto accepted_now = bank.ingest(i).counters().accepted;
      const double rate =
          period_s > 0.0 ? static_cast<double>(accepted_now - actor.accepted_at_last_status[i]) / period_s
                         : 0.0;
      actor.accepted_at_last_status[i] = accepted_now;
      status.sensors().push_back(to_wire(bank.segment(i), actor.name, bank.ingest(i), bank.diagnostics(i),
                                         rate, bank.stale(i, now), bank.calibrated(i)));
    }
  }
  if (!status_writer_->write(&status)) ++publish_failures_;
}

}  // namespace mocap::server
