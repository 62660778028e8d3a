// SPDX-License-Identifier: MIT
// WorkerPool without DDS: what is routed reaches the worker in order, hand-offs wait for a busy worker, a
// failed worker drops its samples and is never waited for. Also run under ThreadSanitizer (build-tsan).
#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace mocap::server {
namespace {

RoutedSample sample(std::size_t actor, std::uint32_t seq) { return {actor, "s", seq, filters::ImuSample{}}; }

/// What the workers saw, and a gate that holds a worker inside its work until the test opens it.
struct Recorder {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::vector<std::uint32_t>> seqs;  ///< per worker, in the order worked on
  std::vector<std::size_t> hand_offs;            ///< per worker
  bool gate_open = true;
  bool inside = false;

  explicit Recorder(std::size_t workers) : seqs(workers), hand_offs(workers, 0) {}

  void work(std::size_t worker, std::span<const RoutedSample> handed) {
    std::unique_lock lock(mutex);
    inside = true;
    changed.notify_all();
    changed.wait(lock, [&] { return gate_open; });
    inside = false;
    ++hand_offs[worker];
    for (const RoutedSample& s : handed) seqs[worker].push_back(s.seq);
  }
  void close_gate() {
    const std::lock_guard lock(mutex);
    gate_open = false;
  }
  void open_gate() {
    {
      const std::lock_guard lock(mutex);
      gate_open = true;
    }
    changed.notify_all();
  }
  void await_inside() {
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return inside; });
  }
};

WorkerPool make_pool(std::size_t workers, std::size_t buffer, Recorder& recorder, std::atomic<int>& done) {
  return WorkerPool(
      workers, buffer, [&recorder](std::size_t w, std::span<const RoutedSample> h) { recorder.work(w, h); },
      [&done] { ++done; }, [](std::size_t, const std::string&) { FAIL() << "no worker fails here"; });
}

TEST(WorkerPool, EachWorkerGetsItsSamplesInOrder) {
  Recorder recorder(2);
  std::atomic<int> done{0};
  WorkerPool pool = make_pool(2, 16, recorder, done);
  pool.start();
  for (std::uint32_t i = 0; i < 10; ++i) pool.route(i % 2, sample(i % 2, i));
  pool.hand_off_all();
  pool.wait_idle();
  EXPECT_EQ(recorder.seqs[0], (std::vector<std::uint32_t>{0, 2, 4, 6, 8}));
  EXPECT_EQ(recorder.seqs[1], (std::vector<std::uint32_t>{1, 3, 5, 7, 9}));
  EXPECT_EQ(done.load(), 2);
  pool.stop();
}

TEST(WorkerPool, NothingRoutedIsNoHandOff) {
  Recorder recorder(1);
  std::atomic<int> done{0};
  WorkerPool pool = make_pool(1, 4, recorder, done);
  pool.start();
  pool.hand_off(0);
  pool.wait_idle();
  EXPECT_EQ(recorder.hand_offs[0], 0U);
  EXPECT_EQ(done.load(), 0);
}

TEST(WorkerPool, WaitIdleWaitsForTheBusyWorker) {
  Recorder recorder(1);
  std::atomic<int> done{0};
  WorkerPool pool = make_pool(1, 4, recorder, done);
  pool.start();
  recorder.close_gate();
  pool.route(0, sample(0, 1));
  pool.hand_off(0);
  recorder.await_inside();
  EXPECT_FALSE(pool.idle(0));
  std::thread opener([&] { recorder.open_gate(); });
  pool.wait_idle();  // returns only once the work is done, whether the gate opens before or after
  opener.join();
  EXPECT_TRUE(pool.idle(0));
  EXPECT_EQ(recorder.seqs[0], std::vector<std::uint32_t>{1});
}

TEST(WorkerPool, AFullBufferIsHandedOffAndNeverGrows) {
  Recorder recorder(1);
  std::atomic<int> done{0};
  WorkerPool pool = make_pool(1, 4, recorder, done);
  pool.start();
  for (std::uint32_t i = 0; i < 10; ++i) pool.route(0, sample(0, i));
  pool.hand_off(0);
  pool.wait_idle();
  EXPECT_EQ(recorder.seqs[0], (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(recorder.hand_offs[0], 3U);  // 4 + 4 + 2
}

TEST(WorkerPool, StopFinishesWhatWasHanded) {
  Recorder recorder(1);
  std::atomic<int> done{0};
  WorkerPool pool = make_pool(1, 8, recorder, done);
  pool.start();
  for (std::uint32_t i = 0; i < 5; ++i) pool.route(0, sample(0, i));
  pool.hand_off(0);
  pool.stop();
  EXPECT_EQ(recorder.seqs[0].size(), 5U);
}

TEST(WorkerPool, AFailedWorkerDropsItsSamplesAndIsNeverWaitedFor) {
  std::mutex mutex;
  std::condition_variable failure;
  std::vector<std::size_t> failed;
  std::string error;
  std::atomic<int> done{0};
  std::atomic<int> worked{0};
  WorkerPool pool(
      2, 4,
      [&](std::size_t w, std::span<const RoutedSample> handed) {
        if (w == 0) throw std::runtime_error("broken filter");
        worked += static_cast<int>(handed.size());
      },
      [&] { ++done; },
      [&](std::size_t w, const std::string& what) {
        const std::lock_guard lock(mutex);
        failed.push_back(w);
        error = what;
        failure.notify_all();
      });
  pool.start();
  pool.route(0, sample(0, 1));
  pool.hand_off(0);
  {
    std::unique_lock lock(mutex);
    failure.wait(lock, [&] { return !failed.empty(); });
  }
  for (std::uint32_t i = 0; i < 10; ++i) pool.route(i % 2, sample(i % 2, i));  // 0's buffer fills: dropped
  pool.hand_off_all();
  pool.wait_idle();
  EXPECT_TRUE(pool.idle(0));
  EXPECT_EQ(worked.load(), 5);
  pool.stop();
  const std::lock_guard lock(mutex);
  EXPECT_EQ(failed, std::vector<std::size_t>{0});
  EXPECT_EQ(error, "broken filter");
}

TEST(WorkerPool, WithoutWorkersEverythingIsANoOp) {
  WorkerPool pool(
      0, 4, [](std::size_t, std::span<const RoutedSample>) { FAIL(); }, [] {},
      [](std::size_t, const std::string&) {});
  pool.start();
  EXPECT_TRUE(pool.empty());
  pool.hand_off_all();
  pool.wait_idle();
  pool.stop();
}

}  // namespace
}  // namespace mocap::server
