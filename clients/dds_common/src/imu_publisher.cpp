// SPDX-License-Identifier: MIT
#include "mocap/clients/imu_publisher.hpp"

#include <stdexcept>
#include <utility>

#include "ImuSamplePubSubTypes.h"
#include "mocap/dds/topics.hpp"
#include "mocap/program/stop_signals.hpp"

namespace mocap::clients {

namespace {

eprosima::fastdds::dds::DataWriter* make_imu_writer(dds::Participant& participant, const dds::QosSpec& qos,
                                                    std::size_t batch) {
  if (batch > mocap::BATCH_LENGTH) {
    throw std::invalid_argument("a batch holds at most " + std::to_string(mocap::BATCH_LENGTH) +
                                " samples, not " + std::to_string(batch));
  }
  return batch == 0 ? participant.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, qos)
                    : participant.make_writer<mocap::ImuBatchPubSubType>(dds::kImuBatchTopic, qos);
}

}  // namespace

ImuPublisher::ImuPublisher(dds::Participant& participant, const dds::QosSpec& qos, std::string hub,
                           std::size_t batch)
    : batch_(batch), writer_(make_imu_writer(participant, qos, batch)) {
  pending_.hub(std::move(hub));
  pending_.samples().reserve(batch_);
}

const char* ImuPublisher::topic() const { return batch_ == 0 ? dds::kImuTopic : dds::kImuBatchTopic; }

dds::WriteResult ImuPublisher::send(mocap::ImuSample sample) {
  if (batch_ == 0) return dds::write_with_retry(*writer_, sample, [] { return program::stop_requested(); });
  pending_.samples().push_back(std::move(sample));
  return pending_.samples().size() >= batch_ ? flush() : dds::WriteResult::kWritten;
}

dds::WriteResult ImuPublisher::flush() {
  if (pending_.samples().empty()) return dds::WriteResult::kWritten;
  const auto written = dds::write_with_retry(*writer_, pending_, [] { return program::stop_requested(); });
  pending_.samples().clear();
  pending_.seq(pending_.seq() + 1);
  return written;
}

}  // namespace mocap::clients
