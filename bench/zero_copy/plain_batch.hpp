// SPDX-License-Identifier: MIT
// What mocap-bench-zero-copy's two processes agree on: the variants, the load, their QoS, and the plain
// batch's topic and clock.
#pragma once

#include <fastdds/rtps/resources/ResourceManagement.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fastdds/dds/topic/Topic.hpp>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "PlainImuBatch.h"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/qos_spec.hpp"

namespace mocap::bench::zero_copy {

using Clock = std::chrono::steady_clock;
using mocap::zero_copy::PlainImuBatch;
using mocap::zero_copy::PlainImuSample;

/// How many samples a PlainImuBatch holds (a literal in the IDL).
constexpr std::size_t kBatchCapacity =
    std::tuple_size_v<std::remove_reference_t<decltype(std::declval<PlainImuBatch>().samples())>>;
// fastddsgen 2.3 declares these types plain without looking at padding: Fast DDS then treats the C++
// object as its CDR bytes (loan_sample, data-sharing), so any padding would shift every field after it.
// These are the CDR sizes (8 + 9 × 8 + 2 × 4; 8 + 32 × 88 + 2 × 4); plain_topic() also compares the type
// support's own size with sizeof, which only the running generated code can tell.
static_assert(sizeof(PlainImuSample) == 88, "PlainImuSample has padding: order its fields largest first");
static_assert(sizeof(PlainImuBatch) == 8 + kBatchCapacity * 88 + 8,
              "PlainImuBatch has padding: order its fields largest first");

constexpr int kSensors = 17;  ///< per hub: one actor's worth, as in mocap-bench
static_assert(kSensors <= static_cast<int>(kBatchCapacity));
constexpr const char* kPlainTopic = "mocap/bench/plain_imu_batch";
constexpr int kDefaultDomain = 95;

enum class Variant { kKeyed, kPlain };

inline const char* to_string(Variant v) { return v == Variant::kKeyed ? "keyed" : "plain"; }

/// What both processes agree on (the reader gets it on its command line).
struct Load {
  int actors = 10;
  double duration_s = 10.0;
  double warmup_s = 1.0;  ///< written but not counted: matching in both directions, first allocations
  double rate_hz = 1000.0;
  int depth = 8;  ///< keep_last batches per hub (mocapd's topics.imu_batch default)
  int domain = kDefaultDomain;
  [[nodiscard]] std::int64_t warm_ticks() const { return std::llround(warmup_s * rate_hz); }
  [[nodiscard]] std::int64_t measured_ticks() const {
    return std::max<std::int64_t>(1, std::llround(duration_s * rate_hz));
  }
  [[nodiscard]] std::uint64_t expected_samples() const {
    return static_cast<std::uint64_t>(measured_ticks()) * static_cast<std::uint64_t>(actors) * kSensors;
  }
};

/// The same reliability and history for both: mocapd's imu_batch QoS (best effort, keep_last `depth` per
/// hub). Keyed, each hub is an instance with a history of its own; unkeyed, all hubs share one instance,
/// so its depth is depth × hubs: the same time per hub before keep_last pushes a batch out.
[[nodiscard]] mocap::dds::QosSpec batch_qos(const Load& load, Variant v);

/// Data-sharing ON, not AUTO: AUTO silently falls back to the transport for a type or QoS that cannot share
/// (a key, no preallocated history), ON makes Fast DDS refuse the endpoint. The directory argument is
/// unused by Fast DDS 2.9, which takes the OS's shared-memory directory.
template <class Qos>
void share_data(Qos& qos) {
  qos.data_sharing().on("");
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_MEMORY_MODE;
}

/// The steady clock in nanoseconds: the stamps both processes compare.
[[nodiscard]] std::int64_t now_ns();

/// The file mapped at `p` in this process (/proc/self/maps), empty for anonymous memory: a loan inside
/// /dev/shm/fast_datasharing_* is the writer's data-sharing pool, read and written in place.
[[nodiscard]] std::string mapped_file(const void* p);

[[nodiscard]] bool is_data_sharing_segment(const std::string& file);

/// Creates the plain type's topic on `participant` (deleted with it). The generated type support is
/// registered as it is: mocap::dds::Participant's DecodableType reports itself unbounded, which
/// data-sharing refuses.
[[nodiscard]] eprosima::fastdds::dds::Topic* plain_topic(mocap::dds::Participant& participant);

}  // namespace mocap::bench::zero_copy
