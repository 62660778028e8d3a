// SPDX-License-Identifier: MIT
#include "plain_batch.hpp"

#include <cinttypes>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fstream>

#include "PlainImuBatchPubSubTypes.h"

namespace mocap::bench::zero_copy {

namespace fdds = eprosima::fastdds::dds;

mocap::dds::QosSpec batch_qos(const Load& load, Variant v) {
  if (v == Variant::kKeyed) return {.depth = load.depth};
  return {.depth = load.depth * load.actors, .max_instances = 1};
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

std::string mapped_file(const void* p) {
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    std::uintptr_t from = 0;
    std::uintptr_t to = 0;
    if (std::sscanf(line.c_str(), "%" SCNxPTR "-%" SCNxPTR, &from, &to) != 2) continue;
    if (address < from || address >= to) continue;
    const auto path = line.find('/');
    return path == std::string::npos ? std::string() : line.substr(path);
  }
  return {};
}

bool is_data_sharing_segment(const std::string& file) {
  return file.find("fast_datasharing") != std::string::npos;
}

fdds::Topic* plain_topic(mocap::dds::Participant& participant) {
  fdds::TypeSupport type(new mocap::zero_copy::PlainImuBatchPubSubType());
  if (!type->is_plain()) throw mocap::dds::DdsError("PlainImuBatch is not a plain type for Fast DDS");
  if (type->m_typeSize != sizeof(PlainImuBatch) + 4) {
    throw mocap::dds::DdsError("PlainImuBatch's CDR size " + std::to_string(type->m_typeSize - 4) +
                               " is not its C++ size " + std::to_string(sizeof(PlainImuBatch)));
  }
  if (type.register_type(participant.get()) != ReturnCode_t::RETCODE_OK)
    throw mocap::dds::DdsError("cannot register PlainImuBatch");
  auto* topic = participant.get()->create_topic(kPlainTopic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw mocap::dds::DdsError(std::string("cannot create topic ") + kPlainTopic);
  return topic;
}

}  // namespace mocap::bench::zero_copy
