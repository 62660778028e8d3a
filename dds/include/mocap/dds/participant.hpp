// SPDX-License-Identifier: MIT
#pragma once

#include <fastdds/rtps/common/Guid.h>

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mocap/dds/decodable_type.hpp"
#include "mocap/dds/qos_spec.hpp"
#include "mocap/dds/well_formed_filter.hpp"

namespace mocap::dds {

/// A DDS entity could not be created; what() names it.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PeerIdentities;

/// Owns one DomainParticipant with one publisher and one subscriber; every entity made through it is
/// deleted with it (delete_contained_entities), so users hold plain non-owning pointers.
class Participant {
 public:
  /// `user_data` is announced in discovery, in clear without security, to every participant of the domain.
  Participant(int domain, const TransportSpec& transport, const std::string& name,
              const std::string& user_data = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// A writer on `topic` for the generated type PubSub (e.g. mocap::ImuSamplePubSubType); `listener`
  /// (optional, outliving the writer) hears its publication-matched changes from the first match on.
  template <class PubSub>
  eprosima::fastdds::dds::DataWriter* make_writer(
      const std::string& topic, const QosSpec& qos,
      eprosima::fastdds::dds::DataWriterListener* listener = nullptr) {
    return make_writer(topic_for<PubSub>(topic), qos, listener);
  }
  /// A reader on `topic` that drops the samples that do not decode whole (WellFormedFilter; their count
  /// is undecodable_samples()).
  template <class PubSub>
  eprosima::fastdds::dds::DataReader* make_reader(const std::string& topic, const QosSpec& qos) {
    return make_filtered_reader(topic_for<PubSub>(topic), qos, WellFormedFilter::kClassName, well_formed_);
  }

  /// A reader on `topic` that only receives what `filter` passes: a content filter registered under
  /// `filter_class`, evaluated before a sample enters the reader's history. `filter` must outlive this and
  /// must drop what does not decode (a PayloadDecoder) as WellFormedFilter does.
  template <class PubSub>
  eprosima::fastdds::dds::DataReader* make_filtered_reader(
      const std::string& topic, const QosSpec& qos, const char* filter_class,
      eprosima::fastdds::dds::IContentFilterFactory& filter) {
    return make_filtered_reader(topic_for<PubSub>(topic), qos, filter_class, filter);
  }

  /// Samples that this participant's readers dropped because they did not decode (a foreign encapsulation,
  /// a truncated payload), mocap/imu's in mocapd excepted (its SensorFilter counts those as invalid).
  [[nodiscard]] std::uint64_t undecodable_samples() const { return well_formed_.dropped(); }

  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }

  /// With security: the certificate subject that the remote participant owning `guid` (the GUID of any
  /// of its entities, e.g. a sample's writer) announced in its identity token, in OpenSSL's one-line
  /// form ("/O=mocap/CN=operator"); empty without security or for a participant not known (any more).
  /// It is text from the network (escape it before showing it), and Fast DDS 2.9 does not compare it with
  /// the certificate it authenticated (docs/security.md, "Who sent a command").
  [[nodiscard]] std::string peer_subject(const eprosima::fastrtps::rtps::GUID_t& guid) const;
  /// The user data that the remote participants known now announced (those that announced some): text
  /// from the network, at most PeerIdentities::kMaxUserDataBytes each.
  [[nodiscard]] std::vector<std::string> peer_user_data() const;

 private:
  template <class PubSub>
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name) {
    return topic_for(name, eprosima::fastdds::dds::TypeSupport(new DecodableType<PubSub>()));
  }
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name, eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::DataWriter* make_writer(eprosima::fastdds::dds::Topic* topic, const QosSpec& qos,
                                                  eprosima::fastdds::dds::DataWriterListener* listener);
  eprosima::fastdds::dds::DataReader* make_reader(eprosima::fastdds::dds::Topic* topic, const QosSpec& qos);
  eprosima::fastdds::dds::DataReader* make_filtered_reader(
      eprosima::fastdds::dds::Topic* topic, const QosSpec& qos, const char* filter_class,
      eprosima::fastdds::dds::IContentFilterFactory& filter);

  WellFormedFilter well_formed_;                ///< registered on the participant, so it outlives it
  std::unique_ptr<PeerIdentities> identities_;  ///< the participant's listener
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::ContentFilteredTopic*> filtered_topics_;
};

/// Waits until the writer has at least `count` matched readers; false on timeout.
bool wait_for_readers(eprosima::fastdds::dds::DataWriter& writer, int count,
                      std::chrono::milliseconds timeout);
/// Waits until the reader has at least `count` matched writers; false on timeout.
bool wait_for_writers(eprosima::fastdds::dds::DataReader& reader, int count,
                      std::chrono::milliseconds timeout);

}  // namespace mocap::dds
