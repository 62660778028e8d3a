// SPDX-License-Identifier: MIT
#include "daemon.hpp"

#include <fastrtps/rtps/common/Guid.h>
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
#include "mocap/server/names.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;

namespace {

/// Samples per ingest turn at most: at 1 kHz × 17 sensors, about 0.1 s of input.
constexpr std::size_t kIngestBatch = 2048;
/// Samples taken between two looks at the clock in an ingest turn, which also ends when the next frame or
/// status is due: a count alone does not keep their pace when each sample costs more (a loaded machine, a
/// sanitizer build, many readers): 2048 samples took a second under ASan beside other tests, and frames
/// came at 1 Hz. 64 samples are a few hundred microseconds in a normal build.
constexpr std::size_t kIngestChunk = 64;
/// Commands remembered to ignore a repeat of.
constexpr std::size_t kRecentCommands = 64;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::vector<std::string> sensor_ids(const ServerConfig& config) {
  std::vector<std::string> ids;
  for (const auto& segment : config.skeleton.segments) ids.push_back(segment.sensor);
  return ids;
}

/// Readers of mocap/imu hold every configured sensor, whatever the configuration's max_instances says.
dds::QosSpec imu_reader_qos(const ServerConfig& config) {
  dds::QosSpec qos = config.topics.imu;
  qos.max_instances = std::max(qos.max_instances, static_cast<int>(config.skeleton.segments.size()));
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

Daemon::Daemon(const ServerConfig& config, std::function<void()> on_fatal)
    : config_(config),
      on_fatal_(std::move(on_fatal)),
      sensor_filter_(sensor_ids(config_), unknown_),
      bank_(config_),
      calibrator_(config_.skeleton, config_.calibration),
      calibration_path_(calibration_path(config_)),
      participant_(config_.domain, daemon_transport(config_), config_.name),
      imu_reader_(participant_.make_filtered_reader<mocap::ImuSamplePubSubType>(
          dds::kImuTopic, imu_reader_qos(config_), SensorFilter::kClassName, sensor_filter_)),
      imu_batch_reader_(
          participant_.make_reader<mocap::ImuBatchPubSubType>(dds::kImuBatchTopic, imu_reader_qos(config_))),
      segment_writer_(participant_.make_writer<mocap::SegmentStatePubSubType>(
          dds::kSegmentTopic, config_.topics.segment, &segment_matches_)),
      skeleton_writer_(participant_.make_writer<mocap::SkeletonFramePubSubType>(
          dds::kSkeletonTopic, config_.topics.skeleton, &skeleton_matches_)),
      status_writer_(
          participant_.make_writer<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config_.topics.status)),
      command_reader_(
          participant_.make_reader<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command)),
      ros2_input_(participant_, config_),
      accepted_at_last_status_(bank_.size(), 0),
      rejection_logged_(bank_.size(), false),
      last_skeleton_(bank_.size(), SkeletonMark{~std::uint64_t{0}, Health::kInitialising}) {
  if (config_.ownership_strength) {
    calibration_channel_.emplace(participant_, config_.name, config_.skeleton.name,
                                 *config_.ownership_strength);
  }
  load_calibration_file();
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    segment_wire_.push_back(to_wire(bank_.estimate(i, steady_ns()), config_.skeleton.name));
  }
  skeleton_wire_.actor(config_.skeleton.name);
  skeleton_wire_.segments() = segment_wire_;
}

void Daemon::load_calibration_file() {
  try {
    const auto calibration = load_calibration(calibration_path_);
    if (!calibration) {
      calibration_message_ = "not calibrated (no " + calibration_path_.string() + ")";
      spdlog::info("{}", calibration_message_);
      return;
    }
    bank_.set_calibration(*calibration);
    std::size_t applied = 0;
    for (std::size_t i = 0; i < bank_.size(); ++i) applied += bank_.calibrated(i) ? 1 : 0;
    calibration_message_ = "loaded " + std::to_string(applied) + " of " + std::to_string(bank_.size()) +
                           " mountings (" + escaped(calibration->pose) + ") from " +
                           calibration_path_.string();
    spdlog::info("{}", calibration_message_);
    // A standby that starts later takes this from the topic's history (transient_local).
    if (calibration_channel_ && !calibration_channel_->publish(bank_.calibration())) ++publish_failures_;
  } catch (const ConfigErrors& e) {
    // A broken calibration file must not keep the server down: it runs uncalibrated and says why.
    for (const auto& error : e.errors()) spdlog::error("{}", error.text());
    calibration_message_ = "not calibrated: " + e.errors().front().text();
  }
}

std::string Daemon::save_calibration_file() {
  try {
    save_calibration(calibration_path_, bank_.calibration());
    spdlog::info("calibration saved to {}", calibration_path_.string());
    return {};
  } catch (const std::exception& e) {
    spdlog::error("calibration not saved: {}", e.what());
    return e.what();
  }
}

std::string Daemon::apply_calibration(const Calibration& calibration) {
  bank_.set_calibration(calibration);
  if (calibration_channel_ && !calibration_channel_->publish(bank_.calibration())) ++publish_failures_;
  return save_calibration_file();
}

bool Daemon::adopt_calibrations() {
  if (!calibration_channel_) return false;
  std::vector<std::string> problems;
  const auto received = calibration_channel_->take(problems);
  for (const auto& problem : problems) spdlog::warn("{}", problem);
  for (const auto& stronger : received) {
    if (calibrator_.active()) adopted_during_calibration_ = true;
    const std::string error = apply_calibration(stronger.calibration);
    calibration_message_ = "calibration of " + stronger.server + " (strength " +
                           std::to_string(stronger.strength) + ", " + escaped(stronger.calibration.pose) +
                           ") adopted" + (error.empty() ? "" : "; not saved: " + error);
    spdlog::info("{}", calibration_message_);
  }
  return !received.empty();
}

CalibrationPhase Daemon::calibration_phase() const {
  if (calibrator_.phase() != CalibrationPhase::kNone && calibrator_.phase() != CalibrationPhase::kDone) {
    return calibrator_.phase();
  }
  return bank_.all_calibrated() ? CalibrationPhase::kDone : CalibrationPhase::kNone;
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
  // No exception may leave the thread (it would end the process without a word): log it, report it.
  try {
    run();
  } catch (const std::exception& e) {
    spdlog::critical("ingest stopped: {}", e.what());
    failed_.store(true);
  } catch (...) {
    spdlog::critical("ingest stopped: unknown exception");
    failed_.store(true);
  }
  if (failed_.load() && on_fatal_) on_fatal_();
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
  take_reloadable(config_, *loaded);  // in place: bank_ keeps pointing at config_'s segments
  for (const std::string& segment : bank_.reconfigure(config_)) {
    spdlog::info("reload: segment {}: new filter parameters, its filter starts again", escaped(segment));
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
  if (calibration_channel_) {
    auto& condition = calibration_channel_->reader().get_statuscondition();
    condition.set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(condition);
  }
  waitset.attach_condition(drain_and_exit_);
  waitset.attach_condition(reload_ready_);

  const auto skeleton_period = std::chrono::nanoseconds(std::llround(1e9 / config_.skeleton_rate_hz));
  const auto status_period = std::chrono::nanoseconds(std::llround(config_.status_period_s * 1e9));
  auto next_skeleton = Clock::now() + skeleton_period;
  auto next_status = Clock::now() + status_period;
  auto last_status = Clock::now();
  publish_status(config_.status_period_s);
  while (!drain_and_exit_.get_trigger_value()) {
    const auto next = std::min(next_skeleton, next_status);
    const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(next - Clock::now());
    fdds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(
                             0, static_cast<uint32_t>(std::max<std::int64_t>(
                                    0, std::min<std::int64_t>(wait.count(), 999'999'999)))));
    apply_reload();
    if (ingest_turn(std::min(next_skeleton, next_status)).bounded) ++overloaded_turns_;
    bool status_changed = handle_commands();
    status_changed = adopt_calibrations() || status_changed;
    log_news();
    const auto now = Clock::now();
    if (now >= next_skeleton) {
      status_changed = publish_skeleton(steady_ns(), false) || status_changed;
      next_skeleton = now + skeleton_period;
    }
    if (now >= next_status || status_changed) {
      publish_status(std::chrono::duration<double>(now - last_status).count());
      last_status = now;
      next_status = now + status_period;
    }
  }
  // Whatever the readers hold when stop arrives is still processed and published.
  std::size_t drained = 0;
  while (const std::size_t n = ingest_turn(Clock::time_point::max()).taken) drained += n;
  log_news();
  publish_skeleton(steady_ns(), true);
  publish_status(std::chrono::duration<double>(Clock::now() - last_status).count());
  spdlog::info("drained {} samples at exit; {} publish failures", drained, publish_failures_);
  for (auto* writer : {segment_writer_, skeleton_writer_, status_writer_}) {
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
  if (calibration_channel_)
    calibration_channel_->writer().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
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
  const std::int64_t now = steady_ns();
  const PushResult r = bank_.push(id, seq, sample, now);
  if (!r.segment) {
    // mocap/imu's filter passes configured sensors only; an ImuBatch's samples arrive unfiltered.
    record_unconfigured(unknown_, id);
    return;
  }
  if (!accepted(r.verdict)) {
    const auto level = rejection_logged_[*r.segment] ? spdlog::level::debug : spdlog::level::warn;
    rejection_logged_[*r.segment] = true;
    spdlog::log(level, "sensor '{}': sample rejected ({}): {}", escaped(id), to_string(r.verdict),
                bank_.ingest(*r.segment).last_error());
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
  mocap::SegmentState& state = segment_wire_[*r.segment];
  fill_wire(state, bank_.estimate(*r.segment, now));
  if (!segment_writer_->write(&state)) ++publish_failures_;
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

std::string Daemon::execute(const mocap::Command& command) {
  const std::string_view actor(command.actor().c_str(), command.actor().size());
  const std::string_view argument(command.argument().c_str(), command.argument().size());
  if (!actor.empty() && actor != config_.skeleton.name) return "rejected: no actor '" + escaped(actor) + "'";
  if (!argument.empty()) {
    if (const auto problem = name_problem(argument, mocap::NAME_LENGTH)) {
      return "rejected: argument '" + escaped(argument) + "': " + *problem;
    }
  }
  switch (command.kind()) {
    case mocap::COMMAND_CALIBRATE_POSE: {
      bank_.frame(steady_ns());
      if (const auto error = calibrator_.start(argument, bank_.frame_stamp_ns()))
        return "rejected: " + *error;
      calibration_command_id_ = command.id();
      adopted_during_calibration_ = false;
      return "accepted";
    }
    case mocap::COMMAND_RESET_HEADING: {
      bank_.reset_heading();
      const Calibration turned = bank_.calibration();  // a copy: apply_calibration sets the bank's own
      const std::string error = apply_calibration(turned);
      return error.empty() ? "done" : "not saved: " + error;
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

bool Daemon::publish_skeleton(std::int64_t now_ns, bool force) {
  const auto frame_estimates = bank_.frame(now_ns);
  bool calibration_changed = false;
  if (calibrator_.active()) {
    calibration_changed = calibrator_.observe(bank_.frame_stamp_ns(), bank_.frame_sensors());
    const bool finished = calibration_changed && !calibrator_.active();
    if (finished && calibrator_.phase() == CalibrationPhase::kDone && adopted_during_calibration_) {
      // Both daemons of a pair calibrated: the stronger one's result is the pair's, and is in force.
      spdlog::info("{}; the stronger daemon's calibration, adopted meanwhile, stays in force",
                   calibrator_.message());
      if (last_command_id_ == calibration_command_id_) last_command_result_ = "done (the stronger daemon's)";
    } else if (finished && calibrator_.phase() == CalibrationPhase::kDone) {
      calibration_message_ = calibrator_.message();
      const std::string error = apply_calibration(calibrator_.result());
      spdlog::info("{}: heading {:.1f} deg", calibrator_.message(),
                   calibrator_.result().heading_rad * 180.0 / std::numbers::pi);
      if (last_command_id_ == calibration_command_id_) {
        last_command_result_ = error.empty() ? "done" : "not saved: " + error;
      }
    } else if (finished) {
      spdlog::warn("calibration failed: {}", calibrator_.message());
      if (last_command_id_ == calibration_command_id_)
        last_command_result_ = "failed: " + calibrator_.message();
    } else if (calibration_changed) {
      spdlog::info("calibration: {}", calibrator_.message());
    }
  }
  // An unchanged skeleton is not sent again: a late joiner gets the last one from TRANSIENT_LOCAL.
  bool changed = force || calibration_changed;
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    const SkeletonMark mark{frame_estimates[i].accepted + frame_estimates[i].rejected,
                            frame_estimates[i].health};
    changed = changed || mark != last_skeleton_[i];
    last_skeleton_[i] = mark;
  }
  if (!changed) return calibration_changed;
  for (std::size_t i = 0; i < frame_estimates.size(); ++i)
    fill_wire(skeleton_wire_.segments()[i], frame_estimates[i]);
  skeleton_wire_.stamp_ns(bank_.frame_stamp_ns());
  skeleton_wire_.frame(skeleton_wire_.frame() + 1);
  if (!skeleton_writer_->write(&skeleton_wire_)) ++publish_failures_;
  return calibration_changed;
}

void Daemon::publish_status(double period_s) {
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
  status.skeleton_readers(matched_readers(*skeleton_writer_));
  mocap::ActorStatus actor;
  actor.actor(config_.skeleton.name);
  actor.calibration(to_wire(calibration_phase()));
  actor.calibration_message(calibrator_.active() || calibrator_.phase() == CalibrationPhase::kFailed
                                ? calibrator_.message()
                                : calibration_message_);
  status.actors().push_back(actor);
  status.last_command_id(last_command_id_);
  status.last_command_result(last_command_result_);
  status.recording(recording_);
  status.take(take_);
  const std::int64_t now = steady_ns();
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    const auto accepted_now = bank_.ingest(i).counters().accepted;
    const double rate =
        period_s > 0.0 ? static_cast<double>(accepted_now - accepted_at_last_status_[i]) / period_s : 0.0;
    accepted_at_last_status_[i] = accepted_now;
    status.sensors().push_back(to_wire(bank_.segment(i), config_.skeleton.name, bank_.ingest(i),
                                       bank_.diagnostics(i), rate, bank_.stale(i, now), bank_.calibrated(i)));
  }
  if (!status_writer_->write(&status)) ++publish_failures_;
}

}  // namespace mocap::server
