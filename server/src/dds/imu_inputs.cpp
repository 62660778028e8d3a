// SPDX-License-Identifier: MIT
#include "imu_inputs.hpp"

#include <algorithm>
#include <utility>

#include "ImuSamplePubSubTypes.h"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/wire/wire.hpp"
#include "wait_set.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;

namespace {

/// Samples taken between two looks at the clock in a turn, which also ends when the next frame or status
/// is due: a count alone does not keep their pace when each sample costs more (a loaded machine, a
/// sanitizer build, many readers), where a whole bound's samples can take a second. 64 samples are a few
/// hundred microseconds in a normal build.
constexpr std::size_t kTurnChunk = 64;

/// Readers of mocap/imu hold every configured sensor, whatever the configuration's max_instances says.
dds::QosSpec imu_reader_qos(const ServerConfig& config) {
  dds::QosSpec qos = config.topics.imu;
  qos.max_instances = std::max(qos.max_instances, static_cast<int>(sensor_ids(config).size()));
  return qos;
}

}  // namespace

std::vector<std::string> sensor_ids(const ServerConfig& config) {
  std::vector<std::string> ids;
  for (const auto& actor : config.actors) {
    for (const auto& segment : actor.skeleton.segments) ids.push_back(segment.sensor);
  }
  return ids;
}

ImuInputs::ImuInputs(dds::Participant& participant, const ServerConfig& config, SensorFilter& filter,
                     BatchFilter& batch_filter, OnSample on_sample)
    : on_sample_(std::move(on_sample)),
      imu_reader_(participant.make_filtered_reader<mocap::ImuSamplePubSubType>(
          dds::kImuTopic, imu_reader_qos(config), SensorFilter::kClassName, filter)),
      imu_batch_reader_(participant.make_filtered_reader<mocap::ImuBatchPubSubType>(
          dds::kImuBatchTopic, config.topics.imu_batch, BatchFilter::kClassName, batch_filter)),
      ros2_input_(participant, config) {}

void ImuInputs::attach(fdds::WaitSet& waitset) {
  attach_data_available(*imu_reader_, waitset);
  attach_data_available(*imu_batch_reader_, waitset);
  ros2_input_.attach(waitset);
}

ImuInputs::Turn ImuInputs::take_turn(std::chrono::steady_clock::time_point deadline) {
  const auto on_ros2 = [this](const std::string& sensor, std::uint32_t seq,
                              const filters::ImuSample& sample) { on_sample_(sensor, seq, sample); };
  Turn turn;
  while (true) {
    const std::size_t chunk = std::min(kTurnChunk, kTurnBound - turn.taken);
    std::size_t taken = dds::take_available<mocap::ImuSample>(
        *imu_reader_,
        [this](const mocap::ImuSample& wire, const auto& /*info*/) {
          on_sample_(view(wire.sensor_id()), wire.seq(), from_wire(wire));
        },
        chunk);
    // A batch is taken whole, one message at a time: its samples may fill the chunk and more. A message
    // counts one sample at least, so that a flood of empty (or invalid) batches still ends the turn.
    while (taken < chunk) {
      std::size_t samples = 0;
      const std::size_t messages = dds::take_available<mocap::ImuBatch>(
          *imu_batch_reader_,
          [&](const mocap::ImuBatch& batch, const auto& /*info*/) {
            samples = batch.samples().size();
            for (const auto& s : batch.samples()) on_sample_(view(s.sensor_id()), s.seq(), from_wire(s));
          },
          1);
      if (messages == 0) break;
      taken += std::max<std::size_t>(samples, 1);
    }
    if (taken < chunk) taken += ros2_input_.take(on_ros2, chunk - taken);
    turn.taken += taken;
    if (taken < chunk) return turn;  // every reader is empty
    // >=: a batch may take the turn past kTurnBound; the next chunk is not computed from it.
    if (turn.taken >= kTurnBound || std::chrono::steady_clock::now() >= deadline) {
      turn.bounded = true;
      return turn;
    }
  }
}

std::uint64_t ImuInputs::samples_lost() const {
  fdds::SampleLostStatus lost;
  imu_reader_->get_sample_lost_status(lost);
  fdds::SampleLostStatus batch_lost;
  imu_batch_reader_->get_sample_lost_status(batch_lost);
  return static_cast<std::uint64_t>(lost.total_count) + static_cast<std::uint64_t>(batch_lost.total_count) +
         ros2_input_.samples_lost();
}

std::uint64_t ImuInputs::samples_rejected() const {
  fdds::SampleRejectedStatus rejected;
  imu_reader_->get_sample_rejected_status(rejected);
  fdds::SampleRejectedStatus batch_rejected;
  imu_batch_reader_->get_sample_rejected_status(batch_rejected);
  return static_cast<std::uint64_t>(rejected.total_count) +
         static_cast<std::uint64_t>(batch_rejected.total_count);
}

}  // namespace mocap::server
