// SPDX-License-Identifier: MIT
// What mocapd's content filters (SensorFilter on mocap/imu, BatchFilter on mocap/imu_batch) share: each is
// the factory and the one instance of itself, made for one reader, and keeps a PayloadDecoder of that
// reader's type (mocap/dds/decodable_type.hpp) for its evaluate().
#pragma once

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <memory>

#include "mocap/dds/decodable_type.hpp"

namespace mocap::server {

class ReaderFilter : public eprosima::fastdds::dds::IContentFilterFactory,
                     public eprosima::fastdds::dds::IContentFilter {
 public:
  ReturnCode_t create_content_filter(const char* /*filter_class_name*/, const char* /*type_name*/,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* /*filter_expression*/,
                                     const ParameterSeq& /*filter_parameters*/,
                                     IContentFilter*& filter_instance) override {
    if (decoder_ == nullptr) decoder_ = dds::make_decoder(data_type);
    if (decoder_ == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    filter_instance = this;
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char* /*filter_class_name*/,
                                     IContentFilter* /*filter_instance*/) override {
    return ReturnCode_t::RETCODE_OK;
  }

 protected:
  ~ReaderFilter() = default;
  /// Whether `payload` decodes whole as the reader's type (only after create_content_filter).
  [[nodiscard]] bool decodes(const SerializedPayload& payload) const { return decoder_->decodes(payload); }

 private:
  std::unique_ptr<dds::PayloadDecoder> decoder_;  ///< of the type the filter was created for
};

}  // namespace mocap::server
