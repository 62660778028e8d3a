// SPDX-License-Identifier: MIT
// How mocap-replay and mocap-sim put IMU samples on the wire: one ImuSample per message on mocap/imu, or
// with a batch size ImuBatch messages on mocap/imu_batch (one message for many samples, as DDS costs per
// message: docs/results/2026-12-performance-batched.md). Writes are write_with_retry()'s, abandoned when a
// stop signal arrived (mocap/program/stop_signals.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <string>

#include "ImuSample.h"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/qos_spec.hpp"
#include "mocap/dds/write.hpp"

namespace mocap::clients {

class ImuPublisher {
 public:
  /// `batch` 0: one ImuSample per message; 1..BATCH_LENGTH: ImuBatch messages from `hub` of at most that
  /// many samples. Throws std::invalid_argument for a larger `batch`.
  ImuPublisher(dds::Participant& participant, const dds::QosSpec& qos, std::string hub, std::size_t batch);

  [[nodiscard]] eprosima::fastdds::dds::DataWriter& writer() const { return *writer_; }
  /// The topic written: mocap/imu or mocap/imu_batch.
  [[nodiscard]] const char* topic() const;
  /// Writes `sample`, or adds it to the batch held and writes that when it is full.
  dds::WriteResult send(mocap::ImuSample sample);
  /// Writes the batch held, if it holds a sample (kWritten otherwise).
  dds::WriteResult flush();

 private:
  std::size_t batch_;
  eprosima::fastdds::dds::DataWriter* writer_;
  mocap::ImuBatch pending_;
};

}  // namespace mocap::clients
