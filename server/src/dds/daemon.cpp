// SPDX-License-Identifier: MIT
#include "daemon.hpp"

#include <spdlog/spdlog.h>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <numbers>
#include <stdexcept>

#include "CommandPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "conversions.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/calibration_file.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;

namespace {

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

}  // namespace

Daemon::Daemon(const ServerConfig& config)
    : config_(config),
      bank_(config_),
      calibrator_(config_.skeleton, config_.calibration),
      calibration_path_(calibration_path(config_)),
      participant_(config_.domain, config_.transport, config_.name),
      imu_reader_(participant_.make_reader<mocap::ImuSamplePubSubType>(dds::kImuTopic, config_.topics.imu)),
      segment_writer_(participant_.make_writer<mocap::SegmentStatePubSubType>(dds::kSegmentTopic,
                                                                              config_.topics.segment)),
      skeleton_writer_(participant_.make_writer<mocap::SkeletonFramePubSubType>(dds::kSkeletonTopic,
                                                                                config_.topics.skeleton)),
      status_writer_(
          participant_.make_writer<mocap::ServerStatusPubSubType>(dds::kStatusTopic, config_.topics.status)),
      command_reader_(
          participant_.make_reader<mocap::CommandPubSubType>(dds::kCommandTopic, config_.topics.command)),
      accepted_at_last_status_(bank_.size(), 0),
      rejection_logged_(bank_.size(), false),
      last_skeleton_(bank_.size(), SkeletonMark{~std::uint64_t{0}, Health::kInitialising}) {
  load_calibration_file();
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    segment_wire_.push_back(to_wire(bank_.estimate(i, steady_ns())));
  }
  skeleton_wire_.skeleton(config_.skeleton.name);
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
                           " mountings (" + calibration->pose + ") from " + calibration_path_.string();
    spdlog::info("{}", calibration_message_);
  } catch (const ConfigErrors& e) {
    // A broken calibration file must not keep the server down: it runs uncalibrated and says why.
    for (const auto& error : e.errors()) spdlog::error("{}", error.text());
    calibration_message_ = "not calibrated: " + calibration_path_.string() + " is malformed (see the log)";
  }
}

void Daemon::save_calibration_file() {
  try {
    save_calibration(calibration_path_, bank_.calibration());
    spdlog::info("calibration saved to {}", calibration_path_.string());
  } catch (const std::exception& e) {
    spdlog::error("calibration not saved: {}", e.what());
    calibration_message_ += " (not saved: " + std::string(e.what()) + ")";
  }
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
  fdds::WaitSet waitset;
  auto& data_condition = imu_reader_->get_statuscondition();
  data_condition.set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(data_condition);
  auto& command_condition = command_reader_->get_statuscondition();
  command_condition.set_enabled_statuses(fdds::StatusMask::data_available());
  waitset.attach_condition(command_condition);
  waitset.attach_condition(drain_and_exit_);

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
    drain();
    bool status_changed = handle_commands();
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
  while (const std::size_t n = drain()) drained += n;
  publish_skeleton(steady_ns(), true);
  publish_status(std::chrono::duration<double>(Clock::now() - last_status).count());
  spdlog::info("drained {} samples at exit; {} publish failures", drained, publish_failures_);
  for (auto* writer : {segment_writer_, skeleton_writer_, status_writer_}) {
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
}

std::size_t Daemon::drain() {
  std::size_t total = 0;
  while (const std::size_t n = dds::take_available<mocap::ImuSample>(
             *imu_reader_, [this](const mocap::ImuSample& wire, const auto& /*info*/) { ingest(wire); })) {
    total += n;
  }
  return total;
}

void Daemon::ingest(const mocap::ImuSample& wire) {
  const std::int64_t now = steady_ns();
  const PushResult r = bank_.push(wire.sensor_id(), wire.seq(), from_wire(wire), now);
  if (!r.segment) {
    if (r.first_unknown)
      spdlog::warn("unknown sensor '{}': its samples are counted and dropped", wire.sensor_id());
    return;
  }
  if (!accepted(r.verdict)) {
    const auto level = rejection_logged_[*r.segment] ? spdlog::level::debug : spdlog::level::warn;
    rejection_logged_[*r.segment] = true;
    spdlog::log(level, "sensor '{}': sample rejected ({}): {}", wire.sensor_id(), to_string(r.verdict),
                bank_.ingest(*r.segment).last_error());
    return;
  }
  if (r.verdict == Verdict::kAcceptedAfterGap) {
    spdlog::warn("sensor '{}': stamp gap above ingest.dt_max_s, filter restarted", wire.sensor_id());
  }
  mocap::SegmentState& state = segment_wire_[*r.segment];
  fill_wire(state, bank_.estimate(*r.segment, now));
  if (!segment_writer_->write(&state)) ++publish_failures_;
}

bool Daemon::handle_commands() {
  bool any = false;
  mocap::Command command;
  fdds::SampleInfo info;
  while (command_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || command.server() != config_.name) continue;
    any = true;
    last_command_id_ = command.id();
    switch (command.kind()) {
      case mocap::COMMAND_CALIBRATE_POSE: {
        bank_.frame(steady_ns());
        const auto error = calibrator_.start(command.argument(), bank_.frame_stamp_ns());
        last_command_result_ = error ? "rejected: " + *error : "accepted";
        break;
      }
      case mocap::COMMAND_RESET_HEADING:
        bank_.reset_heading();
        save_calibration_file();
        last_command_result_ = "accepted";
        break;
      default:
        last_command_result_ = "rejected: unknown command kind " + std::to_string(command.kind());
        break;
    }
    spdlog::info("command {} ({}): {}", command.id(), static_cast<int>(command.kind()), last_command_result_);
  }
  return any;
}

bool Daemon::publish_skeleton(std::int64_t now_ns, bool force) {
  const auto frame_estimates = bank_.frame(now_ns);
  bool calibration_changed = false;
  if (calibrator_.active()) {
    calibration_changed = calibrator_.observe(bank_.frame_stamp_ns(), bank_.frame_sensors());
    if (calibrator_.phase() == CalibrationPhase::kDone && calibration_changed) {
      bank_.set_calibration(calibrator_.result());
      calibration_message_ = calibrator_.message();
      save_calibration_file();
      spdlog::info("{}: heading {:.1f} deg", calibrator_.message(),
                   calibrator_.result().heading_rad * 180.0 / std::numbers::pi);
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
  if (!skeleton_writer_->write(&skeleton_wire_)) ++publish_failures_;
  return calibration_changed;
}

void Daemon::publish_status(double period_s) {
  mocap::ServerStatus status;
  status.server(config_.name);
  status.wall_ns(wall_ns());
  status.unknown_sensor_samples(bank_.unknown_sensor_samples());
  status.last_unknown_sensor(bank_.last_unknown_sensor());
  const CalibrationPhase phase = calibration_phase();
  status.calibration(to_wire(phase));
  status.calibration_message(calibrator_.active() || calibrator_.phase() == CalibrationPhase::kFailed
                                 ? calibrator_.message()
                                 : calibration_message_);
  status.last_command_id(last_command_id_);
  status.last_command_result(last_command_result_);
  const std::int64_t now = steady_ns();
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    const auto accepted_now = bank_.ingest(i).counters().accepted;
    const double rate =
        period_s > 0.0 ? static_cast<double>(accepted_now - accepted_at_last_status_[i]) / period_s : 0.0;
    accepted_at_last_status_[i] = accepted_now;
    status.sensors().push_back(
        to_wire(bank_.segment(i), bank_.ingest(i), rate, bank_.stale(i, now), bank_.calibrated(i)));
  }
  if (!status_writer_->write(&status)) ++publish_failures_;
}

}  // namespace mocap::server
