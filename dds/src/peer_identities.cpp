// SPDX-License-Identifier: MIT
#include "peer_identities.hpp"

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

#include <algorithm>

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
      const auto& data = info.info.m_userData.data_vec();
      Peer peer{announced_subject(info.info),
                std::string(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(
                                                             std::min(data.size(), kMaxUserDataBytes)))};
      if (peer.subject.empty() && peer.user_data.empty()) {
        peers_.erase(prefix);
        return;
      }
      if (peers_.size() >= kMaxPeers && !peers_.contains(prefix)) peers_.erase(peers_.begin());
      peers_[prefix] = std::move(peer);
      return;
    }
    case frtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
    case frtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      peers_.erase(prefix);
      return;
  }
}

std::string PeerIdentities::subject(const frtps::GuidPrefix_t& prefix) const {
  std::lock_guard lock(mutex_);
  const auto it = peers_.find(prefix);
  return it != peers_.end() ? it->second.subject : std::string();
}

std::vector<std::string> PeerIdentities::user_data() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [prefix, peer] : peers_) {
    if (!peer.user_data.empty()) out.push_back(peer.user_data);
  }
  return out;
}

}  // namespace mocap::dds
