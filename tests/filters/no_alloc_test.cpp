// SPDX-License-Identifier: MIT
// The filters must not touch the heap per sample (they run in the server's sample path). A counting
// global operator new, in its own executable so that it replaces allocation for nothing else, counts
// the allocations made while 10k samples are fed to each concrete filter after construction.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "filter_checks.hpp"
#include "mocap/filters/madgwick.hpp"
#include "mocap/filters/robust_two_stage_ekf.hpp"
#include "mocap/filters/single_ekf.hpp"
#include "mocap/filters/two_stage_ekf.hpp"

namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t size, std::size_t alignment) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  // aligned_alloc wants a size that is a multiple of the alignment.
  return alignment > alignof(std::max_align_t)
             ? std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment)
             : std::malloc(size);
}
}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_alloc(size, 0)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t al) {
  if (void* p = counted_alloc(size, static_cast<std::size_t>(al))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t al) { return operator new(size, al); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_alloc(size, 0); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_alloc(size, 0); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace mocap::filters {
namespace {

/// Allocations made while `filter` eats the trace (10k samples, 9D and, with mag removed, 6D).
template <class Filter, class Params>
long allocations_per_run(const Params& params, bool with_mag) {
  test::SimulatedTrace trace = test::noisy_wobble_trace(100.0);
  if (!with_mag) {
    for (ImuSample& s : trace.samples) s.mag_S = ImuSample{}.mag_S;
  }
  Filter filter(params);
  const long before = g_allocations.load();
  for (const ImuSample& s : trace.samples) filter.update(s);
  const long after = g_allocations.load();
  EXPECT_TRUE(filter.state().initialised);
  return after - before;
}

TEST(NoAllocation, CountingOperatorNewSeesAllocations) {
  const long before = g_allocations.load();
  int* volatile p = new int(1);  // volatile: the compiler may not elide this new/delete pair
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(NoAllocation, TwoStageEkfGeometric) {
  TwoStageEkfParams p = TwoStageEkfParams::paper();
  p.decoupling = Decoupling::kGeometric;
  EXPECT_EQ((allocations_per_run<TwoStageEkf>(p, true)), 0);
  EXPECT_EQ((allocations_per_run<TwoStageEkf>(p, false)), 0);
}

TEST(NoAllocation, TwoStageEkfLiteral) {
  TwoStageEkfParams p = TwoStageEkfParams::paper();
  p.decoupling = Decoupling::kLiteral;
  EXPECT_EQ((allocations_per_run<TwoStageEkf>(p, true)), 0);
  EXPECT_EQ((allocations_per_run<TwoStageEkf>(p, false)), 0);
}

TEST(NoAllocation, RobustTwoStageEkf) {
  EXPECT_EQ((allocations_per_run<RobustTwoStageEkf>(RobustTwoStageEkfParams{}, true)), 0);
  EXPECT_EQ((allocations_per_run<RobustTwoStageEkf>(RobustTwoStageEkfParams{}, false)), 0);
  RobustTwoStageEkfParams literal;
  literal.decoupling = Decoupling::kLiteral;
  literal.accel_gate = 2.0;
  EXPECT_EQ((allocations_per_run<RobustTwoStageEkf>(literal, true)), 0);
  EXPECT_EQ((allocations_per_run<RobustTwoStageEkf>(RobustTwoStageEkfParams::paper(), true)), 0);
}

TEST(NoAllocation, SingleEkf) {
  EXPECT_EQ((allocations_per_run<SingleEkf>(SingleEkfParams{}, true)), 0);
  EXPECT_EQ((allocations_per_run<SingleEkf>(SingleEkfParams{}, false)), 0);
}

TEST(NoAllocation, Madgwick) {
  EXPECT_EQ((allocations_per_run<Madgwick>(MadgwickParams{}, true)), 0);
  EXPECT_EQ((allocations_per_run<Madgwick>(MadgwickParams{}, false)), 0);
}

}  // namespace
}  // namespace mocap::filters
