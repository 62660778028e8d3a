// SPDX-License-Identifier: MIT
#include "mocap/dds/well_formed_filter.hpp"

namespace mocap::dds {

namespace fdds = eprosima::fastdds::dds;

/// The filter of the readers of one type.
class WellFormedFilter::Instance final : public fdds::IContentFilter {
 public:
  Instance(std::unique_ptr<PayloadDecoder> decoder, std::atomic<std::uint64_t>& dropped)
      : decoder_(std::move(decoder)), dropped_(dropped) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*sample_info*/,
                const GUID_t& /*reader_guid*/) const override {
    if (decoder_->decodes(payload)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

 private:
  std::unique_ptr<PayloadDecoder> decoder_;
  std::atomic<std::uint64_t>& dropped_;
};

WellFormedFilter::WellFormedFilter() = default;
WellFormedFilter::~WellFormedFilter() = default;

WellFormedFilter::ReturnCode_t WellFormedFilter::create_content_filter(
    const char* /*filter_class_name*/, const char* /*type_name*/, const fdds::TopicDataType* data_type,
    const char* /*filter_expression*/, const ParameterSeq& /*filter_parameters*/,
    fdds::IContentFilter*& filter_instance) {
  auto decoder = make_decoder(data_type);
  if (decoder == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::lock_guard lock(mutex_);
  // An update of an existing filter (Fast DDS passes it back): there is nothing to update.
  if (filter_instance != nullptr && instances_.contains(filter_instance)) return ReturnCode_t::RETCODE_OK;
  auto instance = std::make_unique<Instance>(std::move(decoder), dropped_);
  filter_instance = instance.get();
  instances_.emplace(filter_instance, std::move(instance));
  return ReturnCode_t::RETCODE_OK;
}

WellFormedFilter::ReturnCode_t WellFormedFilter::delete_content_filter(
    const char* /*filter_class_name*/, fdds::IContentFilter* filter_instance) {
  std::lock_guard lock(mutex_);
  return instances_.erase(filter_instance) == 1 ? ReturnCode_t::RETCODE_OK
                                                : ReturnCode_t::RETCODE_BAD_PARAMETER;
}

}  // namespace mocap::dds
