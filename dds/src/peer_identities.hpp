// SPDX-License-Identifier: MIT
// Who the remote participants are, as discovery says, kept by GUID prefix while each is known: the user
// data it announces (a mocapd says which server it is, see Participant) and, with DDS-Security, the
// certificate subject its identity token announces (PKI-DH's dds.cert.sn). Both are text from the network.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace mocap::dds {

/// The participant listener of every Participant. Bounded: a flood of announcements from a hostile
/// network costs at most kMaxPeers entries of at most kMaxSubjectBytes + kMaxUserDataBytes each.
class PeerIdentities : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  static constexpr std::size_t kMaxPeers = 1024;
  static constexpr std::size_t kMaxSubjectBytes = 512;
  static constexpr std::size_t kMaxUserDataBytes = 4096;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

  /// The announced subject of the participant with `prefix`; empty when none is known.
  [[nodiscard]] std::string subject(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
  /// The user data of every known participant that announced some, cut at kMaxUserDataBytes.
  [[nodiscard]] std::vector<std::string> user_data() const;

 private:
  struct Peer {
    std::string subject;
    std::string user_data;
  };
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Peer> peers_;
};

}  // namespace mocap::dds
