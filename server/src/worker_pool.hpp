// SPDX-License-Identifier: MIT
// The threads that run the filters of a fixed share of the actors (server.workers), and the hand-off of
// samples to them. One thread (the ingest thread) routes and hands off; a worker runs what it was handed.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "mocap/filters/imu_sample.hpp"

namespace mocap::server {

/// A sample taken for an actor of a worker. The id is the configuration's (the wire's is in a loan,
/// returned before the worker runs).
struct RoutedSample {
  std::size_t actor;  ///< the daemon's actor number
  std::string_view sensor_id;
  std::uint32_t seq;
  filters::ImuSample sample;
};

/// The ingest thread routes a worker's samples into its `routed` buffer and, when the worker is idle,
/// swaps that with `handed` under the mutex: one lock per hand-off, none per sample. While busy, the
/// worker alone touches its actors and `handed`; the ingest thread touches them only once it saw the
/// worker idle, which stays so until the ingest thread hands it more. Every member function but the
/// constructor is the ingest thread's.
class WorkerPool {
 public:
  /// What worker `worker` does with what it was handed, on its thread.
  using Work = std::function<void(std::size_t worker, std::span<const RoutedSample> handed)>;
  /// Runs on the worker's thread once it is idle again (also when it failed): wakes the ingest thread.
  using OnDone = std::function<void()>;
  /// Runs on the worker's thread when `work` threw; the worker is then idle for good and drops what it
  /// is handed, so the ingest thread never waits for it.
  using OnFailure = std::function<void(std::size_t worker, const std::string& error)>;

  /// `workers` workers (none: every member function is a no-op), each holding `buffer` routed samples
  /// before route() waits for it.
  WorkerPool(std::size_t workers, std::size_t buffer, Work work, OnDone on_done, OnFailure on_failure);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  [[nodiscard]] std::size_t size() const { return workers_.size(); }
  [[nodiscard]] bool empty() const { return workers_.empty(); }

  /// Starts the threads, named "mocapd-worker" and their number from 1.
  void start();
  /// Lets each worker finish what it was handed, ends and joins it (it gets nothing new); idempotent.
  void stop();

  /// Adds a sample to worker `worker`'s next hand-off; a worker a whole buffer behind is waited for and
  /// handed it, so that the buffer never grows.
  void route(std::size_t worker, const RoutedSample& sample);
  [[nodiscard]] bool idle(std::size_t worker);
  /// Waits until `worker` is idle, then hands it what was routed to it, if anything (a failed worker's is
  /// dropped).
  void hand_off(std::size_t worker);
  void hand_off_all();
  /// Waits until every worker is idle: the one way to reach every actor while workers run.
  void wait_idle();

 private:
  struct Worker {
    explicit Worker(std::size_t buffer);
    std::vector<RoutedSample> routed;  ///< the ingest thread's: taken, not handed yet
    std::mutex mutex;
    std::condition_variable changed;   ///< of busy or stopping, either way
    std::vector<RoutedSample> handed;  ///< the worker's while busy, else empty
    bool busy = false;                 ///< guarded by mutex: `handed` is being worked on
    bool stopping = false;             ///< guarded by mutex: ends the thread once it is idle
    bool failed = false;               ///< guarded by mutex: the thread ended on an error; never busy again
    std::thread thread;
  };

  /// A worker's thread: works on what it is handed until stopped; no exception leaves it.
  void run(std::size_t number);
  void work(std::size_t number);

  Work work_;
  OnDone on_done_;
  OnFailure on_failure_;
  std::deque<Worker> workers_;  // a deque: a Worker is neither copied nor moved
};

}  // namespace mocap::server
