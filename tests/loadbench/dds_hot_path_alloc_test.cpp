// SPDX-License-Identifier: MIT
// The DDS calls of mocapd's per-sample path, counted on the calling thread with an interposed malloc:
// a sensor's write(ImuSample), the daemon's loaned take(), its write(SegmentState), and a viewer's take();
// and of its batched path: write(ImuBatch), take(), write(SegmentBatch), take().
// Three participants in one process, so Fast DDS delivers intraprocess, synchronously, on this thread:
// the shared-memory transport's own receive threads are not in the count (heaptrack on a separate process
// covers them: docs/results/2026-12-performance-per-sample.md §3.5).
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <type_traits>

#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "counting_malloc.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;

constexpr int kSensors = 17;

/// Allocations of this thread by call, over the measured rounds.
struct Counts {
  long writes = 0;        ///< write() calls, ImuSample and SegmentState
  long write_allocs = 0;  ///< allocations inside them
  long take_allocs = 0;   ///< allocations inside take() and return_loan()
  long other_allocs = 0;  ///< allocations in the test's own code between the calls
  int incomplete = 0;     ///< rounds in which not every sample went through
};

// Made outside the template below: g++ 12 fails on these initializers inside it (an internal error).
dds::QosSpec test_qos() { return {.depth = 32}; }
dds::TransportSpec default_transport() { return {}; }

/// `rounds` rounds of: each sensor writes a sample, the daemon takes them in one loaned batch and writes
/// one SegmentState each, the viewer takes those (after `warmup` uncounted rounds). With `kBatched`, as
/// mocapd's batched path: the hub writes one ImuBatch of every sensor's sample, the daemon takes it and
/// writes one SegmentBatch with a SegmentState per sample, the viewer takes that.
template <bool kBatched>
Counts dds_round_allocations(int domain, int warmup, int rounds) {
  using InType = std::conditional_t<kBatched, mocap::ImuBatchPubSubType, mocap::ImuSamplePubSubType>;
  using OutType = std::conditional_t<kBatched, mocap::SegmentBatchPubSubType, mocap::SegmentStatePubSubType>;
  using In = std::conditional_t<kBatched, mocap::ImuBatch, mocap::ImuSample>;
  using Out = std::conditional_t<kBatched, mocap::SegmentBatch, mocap::SegmentState>;
  const dds::QosSpec qos = test_qos();
  const dds::TransportSpec transport = default_transport();
  dds::Participant sensor(domain, transport, "alloc-sensor");
  dds::Participant daemon(domain, transport, "alloc-daemon");
  dds::Participant viewer(domain, transport, "alloc-viewer");
  const char* in_topic = kBatched ? dds::kImuBatchTopic : dds::kImuTopic;
  const char* out_topic = kBatched ? dds::kSegmentBatchTopic : dds::kSegmentTopic;
  auto* imu_writer = sensor.make_writer<InType>(in_topic, qos);
  auto* imu_reader = daemon.make_reader<InType>(in_topic, qos);
  auto* seg_writer = daemon.make_writer<OutType>(out_topic, qos);
  auto* seg_reader = viewer.make_reader<OutType>(out_topic, qos);
  Counts c;
  if (!dds::wait_for_readers(*imu_writer, 1, std::chrono::seconds(5)) ||
      !dds::wait_for_readers(*seg_writer, 1, std::chrono::seconds(5)) ||
      !dds::wait_for_writers(*imu_reader, 1, std::chrono::seconds(5)) ||
      !dds::wait_for_writers(*seg_reader, 1, std::chrono::seconds(5))) {
    ADD_FAILURE() << "no match";
    return c;
  }
  mocap::ImuBatch hub;
  hub.hub("a1");
  std::vector<mocap::ImuSample>& samples = hub.samples();
  samples.resize(kSensors);
  std::vector<mocap::SegmentState> states(kSensors);
  for (int i = 0; i < kSensors; ++i) {
    samples[static_cast<std::size_t>(i)].sensor_id("a1-imu-" + std::to_string(10 + i));
    states[static_cast<std::size_t>(i)].segment("a1_s" + std::to_string(10 + i));
    states[static_cast<std::size_t>(i)].sensor_id(samples[static_cast<std::size_t>(i)].sensor_id());
  }
  mocap::SegmentBatch out_batch;  // the daemon's, filled again per batch
  out_batch.actor("a1");
  out_batch.segments().reserve(kSensors);
  const auto write = [&](fdds::DataWriter* writer, void* sample) {
    c.write_allocs += allocations_in([&] { writer->write(sample); });
    ++c.writes;
  };
  const auto take = [&](fdds::DataReader* reader, auto& seq, fdds::SampleInfoSeq& infos) {
    bool ok = false;
    c.take_allocs += allocations_in([&] { ok = reader->take(seq, infos, 256) == ReturnCode_t::RETCODE_OK; });
    return ok;
  };
  const auto give_back = [&](fdds::DataReader* reader, auto& seq, fdds::SampleInfoSeq& infos) {
    c.take_allocs += allocations_in([&] { reader->return_loan(seq, infos); });
  };
  const auto round = [&](int k) {
    for (auto& s : samples) {
      s.seq(static_cast<std::uint32_t>(k));
      s.stamp_ns(1'000'000 * static_cast<std::int64_t>(k + 1));
      if constexpr (!kBatched) write(imu_writer, &s);
    }
    if constexpr (kBatched) write(imu_writer, &hub);
    int taken = 0;
    fdds::LoanableSequence<In> in;
    fdds::SampleInfoSeq in_infos;
    while (take(imu_reader, in, in_infos)) {
      for (fdds::LoanableCollection::size_type i = 0; i < in.length(); ++i) {
        if constexpr (kBatched) {
          out_batch.segments().clear();
          for (const auto& sample : in[i].samples()) {
            auto& state = states[static_cast<std::size_t>(taken++ % kSensors)];
            state.stamp_ns(sample.stamp_ns());
            out_batch.segments().push_back(state);
          }
          write(seg_writer, &out_batch);
        } else {
          auto& state = states[static_cast<std::size_t>(taken++ % kSensors)];
          state.stamp_ns(in[i].stamp_ns());
          write(seg_writer, &state);
        }
      }
      give_back(imu_reader, in, in_infos);
    }
    int viewed = 0;
    fdds::LoanableSequence<Out> out;
    fdds::SampleInfoSeq out_infos;
    while (take(seg_reader, out, out_infos)) {
      for (fdds::LoanableCollection::size_type i = 0; i < out.length(); ++i) {
        if constexpr (kBatched) {
          viewed += static_cast<int>(out[i].segments().size());
        } else {
          ++viewed;
        }
      }
      give_back(seg_reader, out, out_infos);
    }
    if (taken != kSensors || viewed != kSensors) ++c.incomplete;
  };
  for (int k = 0; k < warmup; ++k) round(k);
  c = Counts{};
  const long all = allocations_in([&] {
    for (int k = warmup; k < warmup + rounds; ++k) round(k);
  });
  c.other_allocs = all - c.write_allocs - c.take_allocs;
  return c;
}

/// The assertions of both paths: `messages_per_round` writes each way per round.
void expect_free_take_and_bounded_write(const Counts& c, int messages_per_round, int rounds) {
  EXPECT_EQ(c.incomplete, 0) << "rounds in which not every sample went through";
  EXPECT_EQ(c.writes, 2L * messages_per_round * rounds);
  ::testing::Test::RecordProperty("write_allocations", std::to_string(c.write_allocs));
  std::printf("%ld write() calls: %ld allocations; take()/return_loan(): %ld; test code: %ld\n", c.writes,
              c.write_allocs, c.take_allocs, c.other_allocs);
  EXPECT_EQ(c.take_allocs, 0);
  EXPECT_EQ(c.other_allocs, 0);
  EXPECT_LE(c.write_allocs, c.writes);
}

// Loaned take() never allocates; Fast DDS 2.9's write() does, once per call on this intraprocess path (on
// the shared-memory path more, in the transport: docs/results/2026-12-performance-per-sample.md §3.5). The
// test pins both, so that a change in either direction is noticed.
TEST(DdsHotPathAllocations, LoanedTakeIsFreeAndWriteAllocatesAtMostOnce) {
  const int domain = kHotPathAllocDomains.at(0);
  expect_free_take_and_bounded_write(dds_round_allocations<false>(domain, 200, 1000), kSensors, 1000);
}

// The batched path: one ImuBatch of 17 samples in, one SegmentBatch out. The take of the batch and the
// copies into the reserved SegmentBatch allocate nothing (Name is a fixed_string), so per sample Fast
// DDS's write() allocates at most 1/17 as often as on the per-sample path.
TEST(DdsHotPathAllocations, BatchedLoanedTakeIsFreeAndWriteAllocatesAtMostOncePerBatch) {
  const int domain = kHotPathAllocDomains.at(1);
  expect_free_take_and_bounded_write(dds_round_allocations<true>(domain, 200, 1000), 1, 1000);
}

}  // namespace
}  // namespace mocap::test
