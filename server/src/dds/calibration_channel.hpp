// SPDX-License-Identifier: MIT
// mocap/v2/calibration, the calibration a hot-standby pair shares (docs/deployment.md, "Hot standby"): each
// daemon publishes the calibration it has in force under its own strength, and takes the ones of stronger
// daemons of its actor, so a standby uses the primary's mountings and heading and a switch shows nothing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calibration_peers.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/qos_spec.hpp"
#include "mocap/server/pose_calibration.hpp"

namespace mocap::server {

class CalibrationChannel : public CalibrationPeers {
 public:
  /// Reliable, transient_local, keep_last 1 per instance (actor, strength): a standby that starts later
  /// gets the primary's last calibration at once. Fixed, not configured: the exchange needs exactly this.
  static dds::QosSpec qos();

  /// A writer and a reader on `participant` (which outlives this) for `actor`, as daemon `server` of
  /// `strength` (its dds.ownership_strength). Throws dds::DdsError.
  CalibrationChannel(dds::Participant& participant, std::string server, std::string actor, int strength);

  bool publish(const Calibration& calibration) override;
  std::vector<StrongerCalibration> take(std::vector<std::string>& problems) override;

  [[nodiscard]] eprosima::fastdds::dds::DataReader& reader() const { return *reader_; }
  [[nodiscard]] eprosima::fastdds::dds::DataWriter& writer() const { return *writer_; }

 private:
  std::string server_;
  std::string actor_;
  int strength_;
  eprosima::fastdds::dds::DataWriter* writer_;
  eprosima::fastdds::dds::DataReader* reader_;
};

}  // namespace mocap::server
