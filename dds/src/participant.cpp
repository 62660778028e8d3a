// SPDX-License-Identifier: MIT
#include "mocap/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "mocap/dds/crashed_shm_ports.hpp"
#include "mocap/dds/qos.hpp"
#include "peer_identities.hpp"

namespace mocap::dds {

namespace fdds = eprosima::fastdds::dds;

Participant::Participant(int domain, const TransportSpec& transport, const std::string& name,
                         const std::string& user_data)
    : identities_(std::make_unique<PeerIdentities>()) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  auto qos = participant_qos(transport, name);
  qos.user_data().data_vec({user_data.begin(), user_data.end()});
  std::optional<CrashedShmPorts> crashed_ports;  // held while the participant picks its ports
  if (transport.kind == TransportKind::kShm) crashed_ports.emplace(domain);
  participant_ =
      // Discovery callbacks reach a participant listener whatever its mask; no other status does.
      factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos, identities_.get(),
                                  fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw DdsError("cannot create DDS participant '" + name + "' on domain " + std::to_string(domain) +
                   " with transport " + to_string(transport.kind) +
                   (transport.security.enabled
                        ? " and security (Fast DDS's [SECURITY] errors above say why; e.g. no grant for "
                          "this certificate's subject in the permissions)"
                        : ""));
  }
  fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (!transport.partition.empty()) {
    publisher_qos.partition().push_back(transport.partition.c_str());
    subscriber_qos.partition().push_back(transport.partition.c_str());
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create the publisher/subscriber of participant '" + name + "'");
  }
}

Participant::~Participant() {
  // Fast DDS 2.9 deletes a writer by releasing its history's changes one by one while its periodic
  // heartbeat may still run: a heartbeat that then walks the half-released history (a reader that died
  // keeps it unacknowledged, so heartbeats never stop) loops forever in add_gaps_for_holes_in_history_,
  // holding the writer's lock, and the process never exits (seen in ProcessFaults under ASan). Emptied
  // first, through the API that locks, the history leaves the heartbeat nothing to walk.
  std::vector<fdds::DataWriter*> writers;
  publisher_->get_datawriters(writers);
  for (auto* writer : writers) {
    std::size_t removed = 0;
    writer->clear_history(&removed);
  }
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string Participant::peer_subject(const eprosima::fastrtps::rtps::GUID_t& guid) const {
  return identities_->subject(guid.guidPrefix);
}

std::vector<std::string> Participant::peer_user_data() const { return identities_->user_data(); }

fdds::Topic* Participant::topic_for(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot register type " + type_name);
  }
  auto* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("cannot create topic '" + name + "' of type " + type_name);
  topics_.emplace(name, topic);
  return topic;
}

fdds::DataWriter* Participant::make_writer(fdds::Topic* topic, const QosSpec& qos,
                                           fdds::DataWriterListener* listener) {
  auto* writer = publisher_->create_datawriter(
      topic, writer_qos(qos), listener,
      listener == nullptr ? fdds::StatusMask::none() : fdds::StatusMask::publication_matched());
  if (writer == nullptr)
    throw DdsError("cannot create a writer on '" + topic->get_name() + "' (QoS rejected)");
  return writer;
}

fdds::DataReader* Participant::make_reader(fdds::Topic* topic, const QosSpec& qos) {
  auto* reader = subscriber_->create_datareader(topic, reader_qos(qos));
  if (reader == nullptr)
    throw DdsError("cannot create a reader on '" + topic->get_name() + "' (QoS rejected)");
  return reader;
}

fdds::DataReader* Participant::make_filtered_reader(fdds::Topic* topic, const QosSpec& qos,
                                                    const char* filter_class,
                                                    fdds::IContentFilterFactory& filter) {
  if (participant_->lookup_content_filter_factory(filter_class) == nullptr &&
      participant_->register_content_filter_factory(filter_class, &filter) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(std::string("cannot register the content filter ") + filter_class);
  }
  const std::string name = topic->get_name() + "/" + filter_class;
  auto [it, created] = filtered_topics_.try_emplace(name, nullptr);
  if (created) {
    it->second = participant_->create_contentfilteredtopic(name, topic, filter_class, {}, filter_class);
    if (it->second == nullptr) {
      filtered_topics_.erase(it);
      throw DdsError("cannot create the filtered topic '" + name + "'");
    }
  }
  auto* filtered = it->second;
  auto* reader = subscriber_->create_datareader(filtered, reader_qos(qos));
  if (reader == nullptr) throw DdsError("cannot create a reader on '" + name + "' (QoS rejected)");
  return reader;
}

namespace {

template <class Matched>
bool poll_until(std::chrono::milliseconds timeout, Matched matched) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!matched()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

bool wait_for_readers(fdds::DataWriter& writer, int count, std::chrono::milliseconds timeout) {
  return poll_until(timeout, [&] {
    fdds::PublicationMatchedStatus status;
    writer.get_publication_matched_status(status);
    return status.current_count >= count;
  });
}

bool wait_for_writers(fdds::DataReader& reader, int count, std::chrono::milliseconds timeout) {
  return poll_until(timeout, [&] {
    fdds::SubscriptionMatchedStatus status;
    reader.get_subscription_matched_status(status);
    return status.current_count >= count;
  });
}

}  // namespace mocap::dds
