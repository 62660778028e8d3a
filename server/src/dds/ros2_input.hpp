// SPDX-License-Identifier: MIT
// mocapd's ROS 2 inputs (config `ros2:`, docs/ros2.md): sensor_msgs/msg/Imu topics of ROS 2 IMU drivers,
// each of one configured sensor, and optionally a sensor_msgs/msg/MagneticField topic per sensor, turned into
// the samples mocap/imu carries. They then go through the same ingest checks and counters.
//
// Pairing: an Imu sample takes the newest magnetic field whose stamp is not later than its own and at most
// ingest.dt_max_s older (a driver's magnetometer often runs slower); without one it has no magnetometer.
// Fields are taken from their reader one at a time, for each Imu sample, until one is later than it: a
// field written before its Imu sample (same stamp) is never missed, and fields that run ahead of a
// slower ingest wait in the reader's history (its QoS bounds them), not in a buffer of ours that would
// have to drop the ones still needed.
//
// seq: the low 32 bits of the Imu writer's RTPS sequence number, +1 per sample it wrote, so the ingest
// checks count samples lost on the way as for mocap/imu (a restarted driver is a new writer: one gap).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <functional>
#include <string>
#include <vector>

#include "mocap/dds/participant.hpp"
#include "mocap/filters/imu_sample.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

class Ros2Input {
 public:
  using OnSample =
      std::function<void(const std::string& sensor, std::uint32_t seq, const filters::ImuSample&)>;

  /// One reader per configured topic (topics.ros2_imu QoS); none without a ros2: section.
  Ros2Input(dds::Participant& participant, const ServerConfig& config);

  void attach(eprosima::fastdds::dds::WaitSet& waitset);
  /// take()s at most `limit` Imu samples (and every magnetic field waiting), pairs them and hands each to
  /// `on_sample`; returns how many Imu samples were taken.
  std::size_t take(const OnSample& on_sample, std::size_t limit);
  /// Samples the readers lost on the way (DDS SAMPLE_LOST), all topics together.
  [[nodiscard]] std::uint64_t samples_lost() const;

 private:
  struct Field {
    std::int64_t stamp_ns;
    Eigen::Vector3d mag_uT;
  };
  struct Input {
    std::string sensor;
    eprosima::fastdds::dds::DataReader* imu = nullptr;
    eprosima::fastdds::dds::DataReader* magnetic_field = nullptr;  ///< may be null
    std::deque<Field> fields;  ///< taken: the newest not later than the last Imu sample, and the next one
  };

  /// The field of `input` for a sample at `stamp_ns`, if any: takes fields until one is later than it,
  /// keeping only the newest not later and that one.
  [[nodiscard]] const Field* field_for(Input& input, std::int64_t stamp_ns) const;

  std::int64_t pair_window_ns_;
  std::vector<Input> inputs_;
};

}  // namespace mocap::server
