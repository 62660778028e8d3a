// SPDX-License-Identifier: MIT
// mocapd's DDS side, in the shape of Fast DDS's Application: the constructor builds everything or
// throws naming what failed, start() runs the ingest thread (and its workers), stop() drains them and
// returns. The roles it wires: ImuInputs (the readers), one ActorPipeline per actor (filters and wire),
// WorkerPool (the threads that run them), CalibrationCoordinator, CommandHandler and make_status().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "actor_pipeline.hpp"
#include "batch_filter.hpp"
#include "calibration_channel.hpp"
#include "calibration_coordinator.hpp"
#include "command_handler.hpp"
#include "imu_inputs.hpp"
#include "matched_readers_log.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/daemon_announcement.hpp"
#include "mocap/server/unknown_sensors.hpp"
#include "publish_cadence.hpp"
#include "reload_mailbox.hpp"
#include "segment_data_writers.hpp"
#include "sensor_filter.hpp"
#include "status_report.hpp"
#include "worker_pool.hpp"

namespace mocap::server {

class Daemon {
 public:
  /// `on_fatal` runs on the ingest thread or a worker if it fails (an exception): the caller should stop the
  /// process.
  explicit Daemon(const ServerConfig& config, std::function<void()> on_fatal = {});
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Starts ingesting and publishing on a thread of its own, which starts the workers (server.workers).
  void start();
  /// Drains what was received, publishes it, waits for the acknowledgements and joins the threads;
  /// idempotent, also done by the destructor.
  void stop();
  /// Hands a reloaded configuration (plan_reload()'s, so it has this daemon's segments) to the ingest
  /// thread, which applies it between two turns: bank_.reconfigure(). Any thread.
  void reload(const ServerConfig& config);
  /// The ingest thread or a worker ended on an error (logged): the daemon no longer works.
  [[nodiscard]] bool failed() const { return failed_.load(); }

 private:
  using Clock = std::chrono::steady_clock;

  /// Throws if a daemon that started earlier already serves this one's name or one of its actors on the
  /// domain and partition (daemon_announcement.hpp), after waiting kPeerDiscoveryWait for discovery.
  void refuse_beside_another_daemon() const;
  void ingest_loop();
  void run();
  /// After stop: takes and publishes whatever the readers still hold, then the last frames and status.
  void drain(const PublishCadence& cadence);
  /// Routes one sample to its actor: filters it there and then without workers, else adds it to the
  /// actor's worker's next hand-off; counts an unknown one.
  void route(std::string_view sensor_id, std::uint32_t seq, const filters::ImuSample& sample);
  /// What a worker does with what it was handed: filters it, then publishes its actors' batches.
  void work(std::size_t worker, std::span<const RoutedSample> handed);
  void on_worker_failure(std::size_t worker, const std::string& error);
  /// Without workers, the ingest thread publishes every actor's SegmentBatch after its turn.
  void publish_batches_without_workers();
  /// Publishes each actor's SkeletonFrame if any of its segments changed since its last one (or if
  /// `force`); feeds the calibrations that run with their frame's instant. An actor whose worker is busy
  /// gets its frame once the worker is done (serve_workers()). True if the state of a calibration changed.
  bool publish_skeletons(std::int64_t now_ns, bool force);
  /// publish_skeletons() for actor number `actor`, whose worker (if any) is idle.
  bool publish_skeleton(std::size_t actor, std::int64_t now_ns, bool force);
  /// Per turn: each idle worker gets its owed frames published and its routed samples handed; a busy one
  /// is left at work (its actors wait, the others do not). True if the state of a calibration changed.
  bool serve_workers();
  void publish_status(double period_s);
  /// take()s and acts on every command addressed to this server; returns true if any was.
  bool handle_commands();
  /// Logs what the edge filter and the unknown-id table saw since the last call.
  void log_news();
  /// Applies a configuration reload() handed over, if any.
  void apply_reload();
  /// The actors of worker `worker`: every pool.size()-th from its number on.
  template <class F>
  void for_actors_of(std::size_t worker, F&& f) {
    for (std::size_t a = worker; a < actors_.size(); a += pool_.size()) f(a);
  }

  ServerConfig config_;  // owned: the actors' banks point into it
  std::function<void()> on_fatal_;
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> publish_failures_{0};  ///< counted by the ingest thread and the workers
  std::uint64_t overloaded_turns_ = 0;
  UnknownSensors unknown_;
  SensorFilter sensor_filter_;  // outlive participant_, whose readers use them
  BatchFilter batch_filter_;
  MatchedReadersLog segment_matches_{dds::kSegmentTopic};  // outlive participant_'s writers
  MatchedReadersLog segment_batch_matches_{dds::kSegmentBatchTopic};
  MatchedReadersLog skeleton_matches_{dds::kSkeletonTopic};
  DaemonAnnouncement announcement_;  ///< in the participant's user data
  dds::Participant participant_;
  ImuInputs inputs_;
  SegmentDataWriters writers_;
  eprosima::fastdds::dds::DataWriter* status_writer_;
  eprosima::fastdds::dds::DataReader* command_reader_;
  std::deque<ActorPipeline> actors_;         // a deque: an ActorPipeline is neither copied nor moved
  std::deque<CalibrationChannel> channels_;  ///< with dds.ownership_strength only (a hot-standby pair)
  std::vector<AcceptedRates> rates_;         ///< per actor, for the status
  std::map<std::string, std::size_t, std::less<>> actor_of_sensor_;  ///< for routing a sample
  WorkerPool pool_;               ///< actor a runs on worker a % pool_.size()
  std::vector<bool> frame_owed_;  ///< per worker: a frame of its actors came due while it was busy
  CalibrationCoordinator calibration_;
  CommandHandler commands_;
  eprosima::fastdds::dds::GuardCondition drain_and_exit_;
  eprosima::fastdds::dds::GuardCondition worker_done_;  ///< wakes the ingest thread to serve_workers()
  ReloadMailbox reload_;
  std::thread ingest_;
};

}  // namespace mocap::server
