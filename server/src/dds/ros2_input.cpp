// SPDX-License-Identifier: MIT
#include "ros2_input.hpp"

#include <algorithm>
#include <cmath>

#include "Imu_PubSubTypes.h"
#include "MagneticField_PubSubTypes.h"
#include "mocap/dds/take.hpp"
#include "mocap/server/dds/ros2_wire.hpp"
#include "mocap/server/ros2_names.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;

namespace {

/// Fields kept per sensor, the newest: about a second of a magnetometer at 1 kHz that is ahead of its Imu
/// topic (a driver that writes a burst of fields first, or an Imu reader that has fallen behind).
constexpr std::size_t kFieldsKept = 1024;

}  // namespace

Ros2Input::Ros2Input(dds::Participant& participant, const ServerConfig& config)
    : pair_window_ns_(std::llround(config.ingest.dt_max_s * 1e9)) {
  for (const auto& [topic, sensor] : config.ros2.imu) {
    Input input;
    input.sensor = sensor;
    input.imu = participant.make_reader<sensor_msgs::msg::dds_::Imu_PubSubType>(ros2_dds_topic(topic),
                                                                                config.topics.ros2_imu);
    for (const auto& [field_topic, field_sensor] : config.ros2.magnetic_field) {
      if (field_sensor != sensor) continue;
      input.magnetic_field = participant.make_reader<sensor_msgs::msg::dds_::MagneticField_PubSubType>(
          ros2_dds_topic(field_topic), config.topics.ros2_imu);
    }
    inputs_.push_back(std::move(input));
  }
}

void Ros2Input::attach(fdds::WaitSet& waitset) {
  for (auto& input : inputs_) {
    for (auto* reader : {input.imu, input.magnetic_field}) {
      if (reader == nullptr) continue;
      reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      waitset.attach_condition(reader->get_statuscondition());
    }
  }
}

const Ros2Input::Field* Ros2Input::field_for(Input& input, std::int64_t stamp_ns) const {
  // Fields arrive in stamp order from one driver; the last one not after the sample is its field.
  const auto after = std::upper_bound(input.fields.begin(), input.fields.end(), stamp_ns,
                                      [](std::int64_t stamp, const Field& f) { return stamp < f.stamp_ns; });
  if (after == input.fields.begin()) return nullptr;
  input.fields.erase(input.fields.begin(), after - 1);
  const Field& field = input.fields.front();
  return stamp_ns - field.stamp_ns <= pair_window_ns_ ? &field : nullptr;
}

std::size_t Ros2Input::take(const OnSample& on_sample, std::size_t limit) {
  struct Taken {
    std::uint32_t seq;
    filters::ImuSample sample;
  };
  std::size_t taken = 0;
  std::vector<Taken> samples;
  for (auto& input : inputs_) {
    if (taken >= limit) break;
    samples.clear();
    taken += dds::take_available<sensor_msgs::msg::dds_::Imu_>(
        *input.imu,
        [&](const sensor_msgs::msg::dds_::Imu_& imu, const fdds::SampleInfo& info) {
          const auto seq = static_cast<std::uint32_t>(info.sample_identity.sequence_number().to64long());
          samples.push_back({seq, from_ros2(imu)});
        },
        limit - taken);
    if (input.magnetic_field != nullptr) {
      dds::take_available<sensor_msgs::msg::dds_::MagneticField_>(
          *input.magnetic_field, [&](const sensor_msgs::msg::dds_::MagneticField_& field, const auto&) {
            input.fields.push_back({from_ros2(field.header_().stamp_()), magnetic_field_uT(field)});
            if (input.fields.size() > kFieldsKept) input.fields.pop_front();
          });
    }
    for (auto& [seq, sample] : samples) {
      if (const Field* field = field_for(input, sample.stamp_ns)) sample.mag_S = field->mag_uT;
      on_sample(input.sensor, seq, sample);
    }
  }
  return taken;
}

std::uint64_t Ros2Input::samples_lost() const {
  std::uint64_t lost = 0;
  for (const auto& input : inputs_) {
    for (auto* reader : {input.imu, input.magnetic_field}) {
      if (reader == nullptr) continue;
      fdds::SampleLostStatus status;
      reader->get_sample_lost_status(status);
      lost += static_cast<std::uint64_t>(status.total_count);
    }
  }
  return lost;
}

}  // namespace mocap::server
