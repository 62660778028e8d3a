// SPDX-License-Identifier: MIT
#include "ros2_input.hpp"

#include <cmath>

#include "Imu_PubSubTypes.h"
#include "MagneticField_PubSubTypes.h"
#include "mocap/dds/take.hpp"
#include "mocap/server/ros2_names.hpp"
#include "mocap/wire/ros2_wire.hpp"

namespace mocap::server {

namespace fdds = eprosima::fastdds::dds;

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
  // Imu samples wake the loop; fields are taken for them. (A field reader in the wait set would keep it
  // awake while its fields wait for their Imu samples.)
  for (auto& input : inputs_) {
    input.imu->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
    waitset.attach_condition(input.imu->get_statuscondition());
  }
}

const Ros2Input::Field* Ros2Input::field_for(Input& input, std::int64_t stamp_ns) const {
  auto& fields = input.fields;
  // Held fields far later than the sample are from the sensor's old clock (it rebooted): without this they
  // would stop the taking below until the new clock passed the old one.
  if (!fields.empty() && fields.back().stamp_ns > stamp_ns &&
      fields.back().stamp_ns - stamp_ns > pair_window_ns_)
    fields.clear();
  // Fields come in stamp order from one driver: take them until one is later than the sample, keeping the
  // newest that is not.
  const auto drop_older = [&] {
    while (fields.size() > 1 && fields[1].stamp_ns <= stamp_ns) fields.pop_front();
  };
  while (fields.empty() || fields.back().stamp_ns <= stamp_ns) {
    const std::size_t taken = dds::take_available<sensor_msgs::msg::dds_::MagneticField_>(
        *input.magnetic_field,
        [&](const sensor_msgs::msg::dds_::MagneticField_& field, const auto&) {
          fields.push_back({from_ros2(field.header_().stamp_()), magnetic_field_uT(field)});
        },
        1);
    if (taken == 0) break;
    drop_older();
  }
  drop_older();
  if (fields.empty() || fields.front().stamp_ns > stamp_ns) return nullptr;
  return stamp_ns - fields.front().stamp_ns <= pair_window_ns_ ? &fields.front() : nullptr;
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
    for (auto& [seq, sample] : samples) {
      if (input.magnetic_field != nullptr) {
        if (const Field* field = field_for(input, sample.stamp_ns)) sample.mag_S = field->mag_uT;
      }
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
