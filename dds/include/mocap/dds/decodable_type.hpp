// SPDX-License-Identifier: MIT
// The type support of every mocap topic as Fast DDS sees it: the generated one, with a deserialize() that
// cannot throw, and a check that a payload decodes whole. fastddsgen 2.3's deserialize() catches only
// NotEnoughMemoryException: a payload in a foreign encapsulation throws Fast CDR's BadParamException out
// of take(), in whichever thread takes it; a truncated one is half-written and reported false, which Fast
// DDS 2.9's take() ignores, so the reader would get a sample whose other fields are an older sample's.
// Readers therefore drop what does not decode before it enters their history (WellFormedFilter, and
// mocapd's SensorFilter on mocap/imu), with the PayloadDecoder that the type support makes.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <mutex>

namespace mocap::dds {

/// Tells whether payloads of one type decode whole. Safe to call from several threads (Fast DDS may
/// receive on one per transport).
class PayloadDecoder {
 public:
  virtual ~PayloadDecoder() = default;
  /// True when `payload` is XCDR1 and decodes to the end of the type without running out of bytes.
  [[nodiscard]] virtual bool decodes(const eprosima::fastrtps::rtps::SerializedPayload_t& payload) const = 0;
};

/// What a content filter asks the type support it is created for (Fast DDS hands it a TopicDataType*).
class DecoderSource {
 public:
  /// A decoder with a type support and a sample of its own: it may outlive the participant's type.
  [[nodiscard]] virtual std::unique_ptr<PayloadDecoder> make_decoder() const = 0;

 protected:
  ~DecoderSource() = default;
};

/// The decoder of the generated type support PubSub.
template <class PubSub>
class TypedDecoder final : public PayloadDecoder {
 public:
  bool decodes(const eprosima::fastrtps::rtps::SerializedPayload_t& payload) const override {
    // XCDR1 only (0x0000 big endian, 0x0001 little endian): what fastddsgen 2.3 writes and reads.
    if (payload.data == nullptr || payload.length < 4 || payload.data[0] != 0 || payload.data[1] > 1)
      return false;
    std::lock_guard lock(mutex_);
    try {
      // deserialize() only reads the payload; Fast DDS hands a filter a const one.
      return type_.deserialize(const_cast<eprosima::fastrtps::rtps::SerializedPayload_t*>(&payload),
                               &sample_);
    } catch (...) {
      return false;
    }
  }

 private:
  mutable PubSub type_;
  mutable typename PubSub::type sample_;
  mutable std::mutex mutex_;
};

/// The generated type support PubSub (e.g. mocap::CommandPubSubType) whose deserialize() returns false
/// instead of throwing, and which makes decoders for the content filters of its readers.
template <class PubSub>
class DecodableType final : public PubSub, public DecoderSource {
 public:
  /// Not bounded for Fast DDS: a reader of a bounded type drops a payload above the type's maximum (a
  /// foreign writer's 300-character id) before any filter sees it, with an error in the log and counted
  /// nowhere; so it reaches the filter, which drops and counts it. Every string and sequence stays bounded
  /// in the IDL and in the generated code.
  bool is_bounded() const override { return false; }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
  [[nodiscard]] std::unique_ptr<PayloadDecoder> make_decoder() const override {
    return std::make_unique<TypedDecoder<PubSub>>();
  }
};

/// The decoder for a content filter created for `data_type`, or nullptr when that type support was not
/// made by Participant (not a DecodableType).
[[nodiscard]] inline std::unique_ptr<PayloadDecoder> make_decoder(
    const eprosima::fastdds::dds::TopicDataType* data_type) {
  const auto* source = dynamic_cast<const DecoderSource*>(data_type);
  return source == nullptr ? nullptr : source->make_decoder();
}

}  // namespace mocap::dds
