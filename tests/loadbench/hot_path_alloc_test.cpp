// SPDX-License-Identifier: MIT
// mocapd's per-sample path must not touch the heap: the ingest checks, FilterBank::push of accepted
// samples and the estimate it publishes, for one actor (17 segments) and ten (170), and fill_wire() of an
// estimate into the SegmentState the daemon keeps per segment and writes; the same from ImuBatch messages
// (from_wire() of each sample) to the SegmentBatch of each actor's changed segments. Counted with an
// interposed malloc (counting_malloc.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "bench_config.hpp"
#include "counting_malloc.hpp"
#include "dds/conversions.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"
#include "mocap/server/ingest.hpp"
#include "mocap/wire/wire.hpp"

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
  return server::load_config_text(clients::loadbench::config_yaml(v, "shm", 0, 32, false), "generated");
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

/// What the daemon keeps per actor for the hot path: its FilterBank, one SegmentState per segment, the
/// segments changed in this turn and the SegmentBatch they are copied into.
class Actors {
 public:
  explicit Actors(const server::ServerConfig& config) : config_(config), actors_(config_.actors.size()) {
    for (std::size_t a = 0; a < actors_.size(); ++a) {
      Actor& actor = actors_[a];
      actor.bank = std::make_unique<server::FilterBank>(config_, a);
      for (std::size_t i = 0; i < actor.bank->size(); ++i)
        actor.wire.push_back(server::to_wire(actor.bank->estimate(i, 0), config_.actors[a].skeleton.name));
      actor.changed.reserve(actor.bank->size());
      actor.batch.segments().reserve(actor.bank->size());
    }
  }

  /// push() + estimate() + fill_wire() of one sample of actor `a`; false if it was not accepted whole.
  bool ingest(std::size_t a, std::string_view id, std::uint32_t seq, const filters::ImuSample& s,
              std::int64_t now) {
    Actor& actor = actors_[a];
    const auto r = actor.bank->push(id, seq, s, now);
    if (!r.segment || !server::accepted(r.verdict)) return false;
    mocap::SegmentState& state = actor.wire[*r.segment];
    server::fill_wire(state, actor.bank->estimate(*r.segment, now));
    if (std::find(actor.changed.begin(), actor.changed.end(), *r.segment) == actor.changed.end())
      actor.changed.push_back(*r.segment);
    return state.stamp_ns() == s.stamp_ns;
  }

  /// The end of an ingest turn: every actor's changed segments copied into its SegmentBatch.
  void fill_batches() {
    for (Actor& actor : actors_) {
      actor.batch.segments().clear();
      for (const std::size_t i : actor.changed) actor.batch.segments().push_back(actor.wire[i]);
      actor.changed.clear();
    }
  }

 private:
  struct Actor {
    std::unique_ptr<server::FilterBank> bank;
    std::vector<mocap::SegmentState> wire;
    std::vector<std::size_t> changed;
    mocap::SegmentBatch batch;
  };
  server::ServerConfig config_;
  std::vector<Actor> actors_;
};

/// Every sensor's sample of each tick, one at a time, for `ticks` ticks after a warm-up of 3 s: the
/// allocations of push() + estimate() + fill_wire().
long per_sample_allocations(const Volume& v, std::int64_t ticks) {
  Actors actors(volume_config(v));
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < v.total(); ++i) ids.push_back(clients::loadbench::sensor_id(v, i));
  std::size_t rejected = 0;
  const auto feed = [&](std::int64_t from, std::int64_t to) {
    for (std::int64_t k = from; k < to; ++k) {
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const std::size_t a = i / static_cast<std::size_t>(v.sensors);
        if (!actors.ingest(a, ids[i], static_cast<std::uint32_t>(k), sample_at(i, k), k * kPeriodNs))
          ++rejected;
      }
    }
  };
  feed(0, 3000);
  const long n = allocations_in([&] { feed(3000, 3000 + ticks); });
  EXPECT_EQ(rejected, 0U);
  return n;
}

/// The same samples as each actor's ImuBatch per tick, as mocapd reads mocap/imu_batch: from_wire() of
/// each, the same ingest, and per tick (one batch per actor: a turn) the SegmentBatches filled.
long batched_allocations(const Volume& v, std::int64_t ticks) {
  Actors actors(volume_config(v));
  const auto sensors = static_cast<std::size_t>(v.sensors);
  std::vector<mocap::ImuBatch> wire(static_cast<std::size_t>(v.actors));
  for (std::size_t i = 0; i < v.total(); ++i) {
    wire[i / sensors].samples().emplace_back().sensor_id(clients::loadbench::sensor_id(v, i));
  }
  std::size_t rejected = 0;
  const auto feed = [&](std::int64_t from, std::int64_t to) {
    for (std::int64_t k = from; k < to; ++k) {
      for (std::size_t a = 0; a < wire.size(); ++a) {
        for (std::size_t j = 0; j < sensors; ++j) {
          const filters::ImuSample s = sample_at(a * sensors + j, k);
          mocap::ImuSample& w = wire[a].samples()[j];
          w.seq(static_cast<std::uint32_t>(k));
          w.stamp_ns(s.stamp_ns);
          w.gyro(server::to_wire(s.gyr_S));
          w.accel(server::to_wire(s.acc_S));
          w.mag(server::to_wire(s.mag_S));
        }
        for (const auto& w : wire[a].samples()) {
          if (!actors.ingest(a, server::view(w.sensor_id()), w.seq(), server::from_wire(w), k * kPeriodNs))
            ++rejected;
        }
      }
      actors.fill_batches();
    }
  };
  feed(0, 3000);
  const long n = allocations_in([&] { feed(3000, 3000 + ticks); });
  EXPECT_EQ(rejected, 0U);
  return n;
}

TEST(HotPathAllocations, FilterBankPushOneActor) { EXPECT_EQ(per_sample_allocations({1, 17}, 1000), 0); }

TEST(HotPathAllocations, FilterBankPushTenActors) { EXPECT_EQ(per_sample_allocations({10, 17}, 200), 0); }

TEST(HotPathAllocations, ImuBatchesToSegmentBatchesTenActors) {
  EXPECT_EQ(batched_allocations({10, 17}, 200), 0);
}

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
