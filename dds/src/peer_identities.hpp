// SPDX-License-Identifier: MIT
// Who the remote participants are, as DDS-Security's discovery says: the certificate subject each one's
// identity token announces (PKI-DH's dds.cert.sn), kept by GUID prefix while the participant is known.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#include <map>
#include <mutex>
#include <string>

namespace mocap::dds {

/// The participant listener of a secure Participant. Bounded: a flood of announcements from a hostile
/// network costs at most kMaxPeers entries of at most kMaxSubjectBytes each.
class PeerIdentities : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  static constexpr std::size_t kMaxPeers = 1024;
  static constexpr std::size_t kMaxSubjectBytes = 512;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

  /// The announced subject of the participant with `prefix`; empty when none is known.
  [[nodiscard]] std::string subject(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;

 private:
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> subjects_;
};

}  // namespace mocap::dds
