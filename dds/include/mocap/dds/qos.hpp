// SPDX-License-Identifier: MIT
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

#include "mocap/dds/qos_spec.hpp"

namespace mocap::dds {

/// Explicit transports only: never Fast DDS's builtin SHM + UDP pair, which sends every sample twice.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const TransportSpec& transport,
                                                             const std::string& name);
eprosima::fastdds::dds::DataWriterQos writer_qos(const QosSpec& spec);
eprosima::fastdds::dds::DataReaderQos reader_qos(const QosSpec& spec);

}  // namespace mocap::dds
