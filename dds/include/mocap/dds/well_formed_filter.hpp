// SPDX-License-Identifier: MIT
// The content filter of every reader that Participant makes without one of its own: it passes the samples
// that decode whole and drops the others (decodable_type.hpp says why), in Fast DDS's receive path, before
// they enter the reader's history. One factory per participant, one PayloadDecoder per type.
#pragma once

#include <atomic>
#include <cstdint>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <map>
#include <memory>
#include <mutex>

#include "mocap/dds/decodable_type.hpp"

namespace mocap::dds {

class WellFormedFilter final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  /// The class name under which the factory is registered on a participant.
  static constexpr const char* kClassName = "MOCAP_WELL_FORMED";

  WellFormedFilter();
  ~WellFormedFilter();
  WellFormedFilter(const WellFormedFilter&) = delete;
  WellFormedFilter& operator=(const WellFormedFilter&) = delete;

  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;

  /// Samples dropped so far, on every topic of the participant.
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  class Instance;
  std::mutex mutex_;
  std::map<eprosima::fastdds::dds::IContentFilter*, std::unique_ptr<Instance>> instances_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace mocap::dds
