// SPDX-License-Identifier: MIT
#include "peer_identities.hpp"

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

namespace mocap::dds {

namespace frtps = eprosima::fastrtps::rtps;

namespace {

/// PKI-DH's identity token carries the certificate's subject as dds.cert.sn (OpenSSL's one-line form).
std::string announced_subject(const frtps::ParticipantProxyData& data) {
  for (const auto& property : data.identity_token_.properties()) {
    if (property.name() == "dds.cert.sn") return property.value().substr(0, PeerIdentities::kMaxSubjectBytes);
  }
  return {};
}

}  // namespace

void PeerIdentities::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* /*participant*/,
                                              frtps::ParticipantDiscoveryInfo&& info) {
  const frtps::GuidPrefix_t& prefix = info.info.m_guid.guidPrefix;
  std::lock_guard lock(mutex_);
  switch (info.status) {
    case frtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case frtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
      std::string subject = announced_subject(info.info);
      if (subject.empty()) {
        subjects_.erase(prefix);
        return;
      }
      if (subjects_.size() >= kMaxPeers && !subjects_.contains(prefix)) subjects_.erase(subjects_.begin());
      subjects_[prefix] = std::move(subject);
      return;
    }
    case frtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case frtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      subjects_.erase(prefix);
      return;
  }
}

std::string PeerIdentities::subject(const frtps::GuidPrefix_t& prefix) const {
  std::lock_guard lock(mutex_);
  const auto it = subjects_.find(prefix);
  return it != subjects_.end() ? it->second : std::string();
}

}  // namespace mocap::dds
