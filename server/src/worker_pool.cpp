// SPDX-License-Identifier: MIT
#include "worker_pool.hpp"

#include <pthread.h>

#include <exception>
#include <utility>

namespace mocap::server {

namespace {

/// Names the calling thread (top, perf and /proc/PID/task show it): at most 15 bytes.
void name_this_thread(const std::string& name) {
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

}  // namespace

WorkerPool::Worker::Worker(std::size_t buffer) {
  routed.reserve(buffer);
  handed.reserve(buffer);
}

WorkerPool::WorkerPool(std::size_t workers, std::size_t buffer, Work work, OnDone on_done,
                       OnFailure on_failure)
    : work_(std::move(work)), on_done_(std::move(on_done)), on_failure_(std::move(on_failure)) {
  for (std::size_t w = 0; w < workers; ++w) workers_.emplace_back(buffer);
}

WorkerPool::~WorkerPool() { stop(); }

void WorkerPool::start() {
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    if (!workers_[w].thread.joinable()) workers_[w].thread = std::thread([this, w] { run(w); });
  }
}

void WorkerPool::stop() {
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

void WorkerPool::run(std::size_t number) {
  Worker& worker = workers_[number];
  std::string error;
  try {
    work(number);
    return;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown exception";
  }
  {
    const std::lock_guard lock(worker.mutex);
    worker.failed = true;
    worker.busy = false;
    worker.handed.clear();
  }
  worker.changed.notify_all();
  on_failure_(number, error);
  on_done_();
}

void WorkerPool::work(std::size_t number) {
  Worker& worker = workers_[number];
  name_this_thread("mocapd-worker" + std::to_string(number + 1));
  std::unique_lock lock(worker.mutex);
  while (true) {
    worker.changed.wait(lock, [&] { return worker.busy || worker.stopping; });
    if (!worker.busy) return;  // stopping, and everything handed is done
    lock.unlock();
    work_(number, worker.handed);
    lock.lock();
    worker.handed.clear();
    worker.busy = false;
    worker.changed.notify_all();
    on_done_();
  }
}

void WorkerPool::route(std::size_t worker, const RoutedSample& sample) {
  std::vector<RoutedSample>& routed = workers_[worker].routed;
  if (routed.size() == routed.capacity()) hand_off(worker);
  routed.push_back(sample);
}

bool WorkerPool::idle(std::size_t worker) {
  const std::lock_guard lock(workers_[worker].mutex);
  return !workers_[worker].busy;
}

void WorkerPool::hand_off(std::size_t number) {
  Worker& worker = workers_[number];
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

void WorkerPool::hand_off_all() {
  for (std::size_t w = 0; w < workers_.size(); ++w) hand_off(w);
}

void WorkerPool::wait_idle() {
  for (Worker& worker : workers_) {
    std::unique_lock lock(worker.mutex);
    worker.changed.wait(lock, [&] { return !worker.busy; });
  }
}

}  // namespace mocap::server
