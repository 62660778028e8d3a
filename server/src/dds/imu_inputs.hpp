// SPDX-License-Identifier: MIT
// mocapd's inputs of IMU samples, taken in bounded turns: mocap/imu (filtered to the configured sensors by
// the participant), mocap/imu_batch and the ROS 2 topics of the ros2: section.
#pragma once

#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "batch_filter.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"
#include "ros2_input.hpp"
#include "sensor_filter.hpp"

namespace mocap::server {

/// Every sensor id of the configuration's actors: what mocap/imu's reader passes.
std::vector<std::string> sensor_ids(const ServerConfig& config);

class ImuInputs {
 public:
  using OnSample =
      std::function<void(std::string_view sensor_id, std::uint32_t seq, const filters::ImuSample&)>;
  /// Samples per turn at most: at 1 kHz × 17 sensors, about 0.1 s of input.
  static constexpr std::size_t kTurnBound = 2048;

  /// The readers on `participant` (which outlives this, as do `filter` and `batch_filter`, the filters
  /// of mocap/imu's and mocap/imu_batch's readers); each sample taken goes to `on_sample`.
  ImuInputs(dds::Participant& participant, const ServerConfig& config, SensorFilter& filter,
            BatchFilter& batch_filter, OnSample on_sample);

  /// Wakes `waitset` when a sample arrives.
  void attach(eprosima::fastdds::dds::WaitSet& waitset);

  struct Turn {
    std::size_t taken = 0;
    /// Ended at the bound or the deadline with more waiting: the input exceeds what mocapd takes.
    bool bounded = false;
  };
  /// One bounded turn: take()s at most kTurnBound samples, and none after `deadline` once a chunk is in.
  Turn take_turn(std::chrono::steady_clock::time_point deadline);

  /// Samples that the readers lost (the DDS ones as their status counts them) or rejected.
  [[nodiscard]] std::uint64_t samples_lost() const;
  [[nodiscard]] std::uint64_t samples_rejected() const;

 private:
  OnSample on_sample_;
  eprosima::fastdds::dds::DataReader* imu_reader_;
  eprosima::fastdds::dds::DataReader* imu_batch_reader_;
  Ros2Input ros2_input_;
};

}  // namespace mocap::server
