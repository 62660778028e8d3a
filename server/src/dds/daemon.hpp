// SPDX-License-Identifier: MIT
// mocapd's DDS side, in the shape of Fast DDS's Application: the constructor builds everything or
// throws naming what failed, start() runs the ingest thread (and its workers), stop() drains them and
// returns.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "Command.h"
#include "ImuSample.h"
#include "SegmentState.h"
#include "calibration_channel.hpp"
#include "matched_readers_log.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"
#include "mocap/server/pose_calibration.hpp"
#include "mocap/server/unknown_sensors.hpp"
#include "ros2_input.hpp"
#include "sensor_filter.hpp"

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

  struct Actor;
  struct Worker;

  void ingest_loop();
  void run();
  struct IngestTurn {
    std::size_t taken = 0;
    /// Ended at the batch bound or the deadline with more waiting: the input exceeds what mocapd takes.
    bool bounded = false;
  };
  /// One bounded turn: take()s at most kIngestBatch samples, and none after `deadline` once a chunk is in.
  IngestTurn ingest_turn(Clock::time_point deadline);
  /// Routes one sample (from mocap/imu, an ImuBatch of mocap/imu_batch or a ROS 2 input) to its actor:
  /// filter()s it there and then, or adds it to the actor's worker's next hand-off; counts an unknown one.
  void ingest(std::string_view sensor_id, std::uint32_t seq, const filters::ImuSample& sample);
  /// Checks a sample of `actor`, feeds its segment's filter and publishes the new estimate (per-sample
  /// output): on the ingest thread without workers, else on the actor's worker.
  void filter(Actor& actor, std::string_view sensor_id, std::uint32_t seq, const filters::ImuSample& sample);
  /// Publishes each actor's SkeletonFrame if any of its segments changed since its last one (or if
  /// `force`); feeds the calibrations that run with their frame's instant. Returns true if the state of a
  /// calibration changed.
  /// An actor whose worker is busy gets its frame once the worker is done (serve_workers()).
  bool publish_skeletons(std::int64_t now_ns, bool force);
  /// publish_skeletons() for one actor, whose worker (if any) is idle.
  bool publish_skeleton(Actor& actor, std::int64_t now_ns, bool force);
  /// Publishes each actor's SegmentBatch of the segments that changed since the last one, if any did.
  void publish_segment_batches();
  /// The same for one actor: on the ingest thread without workers, else on the actor's worker.
  void publish_segment_batch(Actor& actor);
  /// `writer`->write(sample) under `mutex`, for the writers that the workers share (segment, segments).
  /// DataWriter::write() is thread-safe but for the key: Fast DDS 2.9 computes it before it takes the
  /// writer's lock, with the generated getKey(), which serialises into one buffer and one MD5 state per
  /// type, so two workers writing one keyed type at once corrupt each other's instance handle
  /// (ThreadSanitizer found it, docs/daemon.md "Threads"). Uncontended without workers; with them, what it
  /// serialises is mostly serialised inside write() already, under the writer's own lock.
  bool write_shared(eprosima::fastdds::dds::DataWriter& writer, std::mutex& mutex, void* sample);
  void publish_status(double period_s);
  /// take()s and acts on every command addressed to this server; returns true if any was.
  bool handle_commands();
  /// What a command does; the text is its result for ServerStatus.last_command_result.
  std::string execute(const mocap::Command& command);
  /// Logs what the edge filter and the unknown-id table saw since the last call.
  void log_news();
  /// Applies a configuration reload() handed over, if any.
  void apply_reload();
  /// A sample taken for an actor of a worker: what ingest() passes on. The id is the configuration's (the
  /// wire's is in a loan, returned before the worker runs).
  struct RoutedSample {
    Actor* actor;
    std::string_view sensor_id;
    std::uint32_t seq;
    filters::ImuSample sample;
  };
  /// A thread that runs the filters of a fixed share of the actors. The ingest thread routes their samples
  /// into `routed` and, when the worker is idle, swaps that with `handed` under the mutex: one lock per
  /// hand-off, none per sample. While busy, the worker alone touches its actors (filters, segment wire,
  /// changed list, batch) and `handed`; the ingest thread touches them only once it saw the worker idle,
  /// which stays so until the ingest thread hands it more.
  struct Worker {
    explicit Worker(std::size_t worker_number);
    std::size_t number;  ///< for the logs
    std::vector<Actor*> actors;
    std::vector<RoutedSample> routed;  ///< the ingest thread's: taken, not handed yet
    /// A frame of its actors came due while it was busy (the ingest thread's): published once it is done.
    bool skeleton_owed = false;
    std::mutex mutex;
    std::condition_variable changed;   ///< of busy or stopping, either way
    std::vector<RoutedSample> handed;  ///< the worker's while busy, else empty
    bool busy = false;                 ///< guarded by mutex: `handed` is being worked on
    bool stopping = false;             ///< guarded by mutex: ends the thread once it is idle
    bool failed = false;               ///< guarded by mutex: the thread ended on an error; it is never busy
    std::thread thread;
  };
  void start_workers();
  /// Lets each worker finish what it was handed, ends and joins it (it gets nothing new).
  void stop_workers();
  /// A worker's thread: works on what it is handed until stopped; no exception leaves it.
  void worker_loop(Worker& worker);
  void work(Worker& worker);
  [[nodiscard]] static bool idle(Worker& worker);
  /// Waits until `worker` is idle, then hands it what was routed to it, if anything (a failed worker's is
  /// dropped).
  void hand_off(Worker& worker);
  /// Waits until every worker is idle: for whatever touches every actor (commands, a calibration adopted,
  /// a reload, the status).
  void wait_for_workers();
  /// Per turn: each idle worker gets its owed frames published and its routed samples handed; a busy one is
  /// left at work (its actors wait, the others do not). Returns true if the state of a calibration changed.
  bool serve_workers();
  /// What an actor has: its segments' filters, its pose calibration and the wire messages of its
  /// segments (kept from sample to sample with their names set: the hot path copies no string).
  struct Actor {
    /// Actor number `index` of `config`, which outlives it.
    Actor(const ServerConfig& config, std::size_t index);
    const std::string& name;   ///< its skeleton.name
    Worker* worker = nullptr;  ///< the thread that runs its filter; none with server.workers 0
    FilterBank bank;
    PoseCalibrator calibrator;
    std::filesystem::path calibration_path;
    std::string calibration_message;  ///< when no calibration runs: what is in force
    /// With dds.ownership_strength only (a hot-standby pair).
    std::optional<CalibrationChannel> calibration_channel;
    /// A stronger daemon's calibration was adopted while this one's own ran: its result is not used.
    bool adopted_during_calibration = false;
    /// Addressed by the calibration command calibration_command_id_; its outcome once its calibration ended.
    bool in_calibration_command = false;
    std::optional<std::string> calibration_outcome;
    std::vector<std::uint64_t> accepted_at_last_status;
    std::vector<bool> rejection_logged;
    /// What the last SkeletonFrame said per segment: samples judged, health.
    std::vector<std::pair<std::uint64_t, Health>> last_skeleton;
    std::vector<mocap::SegmentState> segment_wire;
    mocap::SkeletonFrame skeleton_wire;
    /// The segments whose estimate changed in this ingest turn, in the order they did, for its batch.
    std::vector<std::size_t> changed;
    std::vector<bool> in_changed;
    mocap::SegmentBatch batch_wire;
    bool segment_per_sample;
  };

  /// "actor 'NAME': " in a daemon of several actors, before what a line or a result says of one; empty
  /// in a daemon of one, where the name would tell nothing.
  [[nodiscard]] std::string whose(const Actor& actor) const;
  void load_calibration_file(Actor& actor);
  /// Puts `calibration` in force for `actor`, saves it and publishes it to the standby daemons (if any); the
  /// save's error text, or empty when it was written.
  std::string apply_calibration(Actor& actor, const Calibration& calibration);
  /// Adopts the calibrations of stronger daemons that arrived (hot standby); returns true if one was.
  bool adopt_calibrations();
  /// Saves the calibration in force; the error text, or empty when it was written.
  std::string save_calibration_file(Actor& actor);
  [[nodiscard]] static CalibrationPhase calibration_phase(const Actor& actor);
  /// Feeds `actor`'s running calibration with its last frame; returns true if its state changed.
  bool observe_calibration(Actor& actor);
  /// The result of the calibration command once every actor it addressed has ended its calibration.
  void report_calibration_command();
  /// The actors a command addresses: the one named, or every one for an empty name; empty if none is
  /// called so.
  std::vector<Actor*> addressed(std::string_view actor);

  ServerConfig config_;  // owned: the actors' banks point into it
  std::function<void()> on_fatal_;
  UnknownSensors unknown_;
  SensorFilter sensor_filter_;  // outlives participant_, whose reader uses it
  std::uint32_t last_command_id_ = 0;
  std::string last_command_result_;
  std::uint32_t calibration_command_id_ = 0;  ///< the command whose calibrations run or ran last
  /// (writer, id) of recent commands: a command sent again (mocap-command retries) is acted on once.
  std::deque<std::pair<std::string, std::uint32_t>> recent_commands_;
  bool recording_ = false;
  std::string take_;
  MatchedReadersLog segment_matches_{dds::kSegmentTopic};  // outlive participant_'s writers
  MatchedReadersLog segment_batch_matches_{dds::kSegmentBatchTopic};
  MatchedReadersLog skeleton_matches_{dds::kSkeletonTopic};
  dds::Participant participant_;
  eprosima::fastdds::dds::DataReader* imu_reader_;
  eprosima::fastdds::dds::DataReader* imu_batch_reader_;
  eprosima::fastdds::dds::DataWriter* segment_writer_;
  eprosima::fastdds::dds::DataWriter* segment_batch_writer_;
  std::mutex segment_write_mutex_;        ///< write_shared() of segment_writer_
  std::mutex segment_batch_write_mutex_;  ///< write_shared() of segment_batch_writer_
  eprosima::fastdds::dds::DataWriter* skeleton_writer_;
  eprosima::fastdds::dds::DataWriter* status_writer_;
  eprosima::fastdds::dds::DataReader* command_reader_;
  Ros2Input ros2_input_;
  std::deque<Actor> actors_;    // a deque: an Actor is neither copied nor moved
  std::deque<Worker> workers_;  // nor is a Worker; empty with server.workers 0
  /// Sensor id → its actor, for routing a sample.
  std::map<std::string, Actor*, std::less<>> actor_of_sensor_;
  eprosima::fastdds::dds::GuardCondition drain_and_exit_;
  eprosima::fastdds::dds::GuardCondition reload_ready_;
  eprosima::fastdds::dds::GuardCondition worker_done_;  ///< wakes the ingest thread to serve_workers()
  std::mutex reload_mutex_;
  std::optional<ServerConfig> pending_reload_;  ///< guarded by reload_mutex_
  std::thread ingest_;
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> publish_failures_{0};  ///< counted by the ingest thread and the workers
  std::uint64_t overloaded_turns_ = 0;
};

}  // namespace mocap::server
