// SPDX-License-Identifier: MIT
// What a daemon of a hot-standby pair shares with the other daemons of its actor: the calibration in force.
// CalibrationChannel carries it over DDS; the calibration coordinator sees only this interface.
#pragma once

#include <string>
#include <vector>

#include "mocap/server/pose_calibration.hpp"

namespace mocap::server {

/// A calibration a stronger daemon published.
struct StrongerCalibration {
  Calibration calibration;
  std::string server;  ///< its server.name, escaped
  int strength = 0;
};

class CalibrationPeers {
 public:
  virtual ~CalibrationPeers() = default;
  /// Publishes `calibration` as the one in force here; false if the write failed.
  virtual bool publish(const Calibration& calibration) = 0;
  /// Takes what arrived: the calibrations of this actor from stronger daemons, in arrival order. Its own
  /// and weaker ones are dropped, and so are those that cannot be used (each problem goes to `problems`).
  virtual std::vector<StrongerCalibration> take(std::vector<std::string>& problems) = 0;
};

}  // namespace mocap::server
