// SPDX-License-Identifier: MIT
// mocapd's per-sample path must not touch the heap: the ingest checks, FilterBank::push of accepted
// samples and the estimate it publishes, for one actor (17 segments) and ten (170), and fill_wire() of an
// estimate into the SegmentState the daemon keeps per segment and writes. Counted with an interposed malloc
// (counting_malloc.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "bench_config.hpp"
#include "counting_malloc.hpp"
#include "dds/conversions.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"
#include "mocap/server/ingest.hpp"

namespace mocap::test {
namespace {

using clients::loadbench::Volume;

constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz

/// The sample of sensor `i` at tick `k`: level, turning about the vertical, magnetometer consistent.
filters::ImuSample sample_at(std::size_t i, std::int64_t k) {
  filters::ImuSample s;
  s.stamp_ns = 1'000'000'000 + k * kPeriodNs;
  const double yaw = 0.37 * static_cast<double>(i) + 0.5e-3 * static_cast<double>(k);
  s.gyr_S = {0.0, 0.0, 0.5};
  s.acc_S = {0.0, 0.0, 9.81};
  s.mag_S = {0.2 * std::sin(yaw), 0.2 * std::cos(yaw), -0.4};
  return s;
}

server::ServerConfig volume_config(const Volume& v) {
  return server::load_config_text(clients::loadbench::config_yaml(v, "shm", 0, 32), "generated");
}

TEST(HotPathAllocations, CountingMallocSeesAllocations) {
  EXPECT_EQ(allocations_in([] {
              void* volatile p = std::malloc(24);
              std::free(p);
            }),
            1);
  EXPECT_EQ(allocations_in([] {
              int* volatile p = new int(1);  // volatile: the new/delete pair may not be elided
              delete p;
            }),
            1);
  EXPECT_EQ(allocations_in([] { [[maybe_unused]] std::string s(100, 'x'); }), 1);
}

TEST(HotPathAllocations, IngestCheckAcceptsWithoutAllocating) {
  server::IngestCheck check{server::IngestConfig{}};
  for (std::int64_t k = 0; k < 100; ++k) {
    auto s = sample_at(0, k);
    ASSERT_TRUE(server::accepted(check.check(static_cast<std::uint32_t>(k), s, s.stamp_ns)));
  }
  const long n = allocations_in([&] {
    for (std::int64_t k = 100; k < 10'100; ++k) {
      auto s = sample_at(0, k);
      if (!server::accepted(check.check(static_cast<std::uint32_t>(k), s, s.stamp_ns))) std::abort();
    }
  });
  EXPECT_EQ(n, 0);
}

/// push() + estimate() + fill_wire() of every sensor for `ticks` ticks after a warm-up of 3 s, as the daemon
/// does (one SegmentState kept per segment): allocations.
long bank_allocations(const Volume& v, std::int64_t ticks) {
  const auto config = volume_config(v);
  server::FilterBank bank(config);
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < v.total(); ++i) ids.push_back(clients::loadbench::sensor_id(v, i));
  std::vector<mocap::SegmentState> wire;
  for (std::size_t i = 0; i < bank.size(); ++i) wire.push_back(server::to_wire(bank.estimate(i, 0), "actor"));
  std::size_t rejected = 0;
  const auto feed = [&](std::int64_t from, std::int64_t to, bool publish) {
    for (std::int64_t k = from; k < to; ++k) {
      const std::int64_t now = k * kPeriodNs;
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const auto r = bank.push(ids[i], static_cast<std::uint32_t>(k), sample_at(i, k), now);
        if (!r.segment || !server::accepted(r.verdict)) {
          ++rejected;
          continue;
        }
        if (publish) {
          mocap::SegmentState& state = wire[*r.segment];
          server::fill_wire(state, bank.estimate(*r.segment, now));
          if (state.stamp_ns() != sample_at(i, k).stamp_ns) ++rejected;
        }
      }
    }
  };
  feed(0, 3000, true);
  const long n = allocations_in([&] { feed(3000, 3000 + ticks, true); });
  EXPECT_EQ(rejected, 0U);
  return n;
}

TEST(HotPathAllocations, FilterBankPushOneActor) { EXPECT_EQ(bank_allocations({1, 17}, 1000), 0); }

TEST(HotPathAllocations, FilterBankPushTenActors) { EXPECT_EQ(bank_allocations({10, 17}, 200), 0); }

/// fill_wire() leaves the names alone (they are set once, when the daemon makes the message), so a sample
/// costs no allocation whatever the length of its segment name and sensor id.
TEST(HotPathAllocations, FillWireCopiesNoNameOfAnyLength) {
  server::SegmentConfig seg;
  seg.name = "left_upper_arm_segment_with_a_name_far_beyond_the_small_string_buffer";
  seg.sensor = "xsens-awinda-00B4ABCD-on-the-left-upper-arm";
  server::SegmentEstimate e;
  e.segment = &seg;
  mocap::SegmentState state = server::to_wire(e, "actor");
  e.stamp_ns = 42;
  EXPECT_EQ(allocations_in([&] { server::fill_wire(state, e); }), 0);
  EXPECT_EQ(state.stamp_ns(), 42);
  EXPECT_EQ(state.segment(), seg.name);
}

}  // namespace
}  // namespace mocap::test
