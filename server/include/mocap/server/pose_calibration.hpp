// SPDX-License-Identifier: MIT
// Pose calibration: from the subject holding a known pose, each sensor's mounting on its segment, and
// the skeleton frame's heading. Pure math on sensor orientations; the daemon feeds it and applies the
// result (docs/skeleton.md has the derivation).
//
// A still pose fixes every segment's orientation up to one unknown: which way the subject faces, since
// a sensor's yaw on its segment cannot be told from gravity. Bending a hinge joint (a knee, an elbow)
// fixes it: the joint's rotation axis, measured in the earth frame, is the hinge axis turned by the
// subject's heading, whatever the mountings and wherever north is.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mocap/filters/conventions.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/states.hpp"

namespace mocap::server {

/// One sensor's orientation at the instant of a skeleton frame.
struct SensorReading {
  filters::Quat q_StoE{1.0, 0.0, 0.0, 0.0};  ///< sensor → earth
  bool ready = false;                        ///< false: initialising or stale, q_StoE means nothing
};

class PoseCalibrator {
 public:
  /// `skeleton` ordered parents first, as the FilterBank's segments.
  PoseCalibrator(const SkeletonConfig& skeleton, const CalibrationConfig& config);

  /// Starts (or restarts) a calibration in `pose` (empty: the configured one) at `stamp_ns` (0: before any
  /// sample; the time-out then counts from the first observe()). Returns why it cannot start (an unknown
  /// pose), or nothing.
  std::optional<std::string> start(std::string_view pose, std::int64_t stamp_ns);

  /// One look at every sensor (indexed like the segments) at one instant. Returns true when the phase
  /// changed.
  bool observe(std::int64_t stamp_ns, std::span<const SensorReading> sensors);

  [[nodiscard]] CalibrationPhase phase() const { return phase_; }
  [[nodiscard]] bool active() const {
    return phase_ == CalibrationPhase::kHoldPose || phase_ == CalibrationPhase::kAwaitBend;
  }
  /// For people: what the subject should do now, or what failed.
  [[nodiscard]] const std::string& message() const { return message_; }
  /// The result, once phase() is kDone.
  [[nodiscard]] const Calibration& result() const { return result_; }

 private:
  struct Hinge {
    std::size_t segment;
    std::size_t parent;
    Eigen::Vector3d axis_B;  ///< the flexion axis in the body frame in the pose
  };

  bool fail(std::string why);
  bool observe_hold(std::int64_t stamp_ns, std::span<const SensorReading> sensors);
  bool observe_bend(std::span<const SensorReading> sensors);
  /// Ends the calibration with the subject facing `heading_rad`.
  bool finish(double heading_rad);

  std::vector<std::string> sensors_;
  std::vector<std::optional<std::size_t>> parents_;
  std::vector<std::string> segment_names_;
  CalibrationConfig config_;
  std::vector<Hinge> hinges_;

  CalibrationPhase phase_ = CalibrationPhase::kNone;
  std::string message_ = "not calibrated";
  std::string pose_;
  std::vector<filters::Quat> q_pose_B_;          ///< each segment's orientation in the body frame in the pose
  std::optional<std::int64_t> start_ns_;         ///< nullopt: started before any sample
  std::optional<std::int64_t> window_start_ns_;  ///< nullopt: no still window open
  std::vector<filters::Quat> window_first_;      ///< each sensor at the start of the still window
  std::vector<Eigen::Vector4d> window_sum_;      ///< sums of the window's quaternions, for the mean
  std::vector<filters::Quat> q_StoE_pose_;       ///< each sensor's mean orientation in the held pose
  double heading_cos_ = 0.0;                     ///< weighted sums of the heading seen by bending hinges
  double heading_sin_ = 0.0;
  int bends_seen_ = 0;
  Calibration result_;
};

}  // namespace mocap::server
