// SPDX-License-Identifier: MIT
#include "mocap/server/pose_calibration.hpp"

#include <cmath>
#include <numbers>

#include "mocap/filters/param_field.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/filters/stamp.hpp"

namespace mocap::server {

namespace {

/// Observations of a bent hinge before the heading is trusted: half a second of one knee at 60 Hz.
constexpr int kBendsNeeded = 30;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string seconds(double s) { return filters::format_value(s) + " s"; }
std::string degrees(double d) { return filters::format_value(d) + "°"; }

}  // namespace

PoseCalibrator::PoseCalibrator(const SkeletonConfig& skeleton, const CalibrationConfig& config)
    : config_(config) {
  std::map<std::string, std::size_t, std::less<>> by_name;
  for (const auto& seg : skeleton.segments) {
    const auto it = by_name.find(seg.parent);
    parents_.push_back(it != by_name.end() ? std::optional<std::size_t>(it->second) : std::nullopt);
    by_name.emplace(seg.name, sensors_.size());
    sensors_.push_back(seg.sensor);
    segment_names_.push_back(seg.name);
  }
  for (const auto& h : config.hinges) {
    const auto it = by_name.find(h.segment);
    if (it == by_name.end() || !parents_[it->second]) continue;  // load_config reports these
    hinges_.push_back({it->second, *parents_[it->second], h.axis});
  }
}

std::optional<std::string> PoseCalibrator::start(std::string_view pose, std::int64_t stamp_ns) {
  const std::string name = pose.empty() ? config_.pose : std::string(pose);
  const auto it = config_.poses.find(name);
  if (name != "npose" && it == config_.poses.end()) {
    std::string known = "npose";
    for (const auto& [p, unused] : config_.poses) known += ", " + p;
    return "unknown pose '" + name + "' (known: " + known + ")";
  }
  pose_ = name;
  q_pose_B_.assign(sensors_.size(), filters::Quat(1.0, 0.0, 0.0, 0.0));
  if (it != config_.poses.end()) {
    for (std::size_t i = 0; i < sensors_.size(); ++i) {
      if (auto s = it->second.find(segment_names_[i]); s != it->second.end()) q_pose_B_[i] = s->second;
    }
  }
  phase_ = CalibrationPhase::kHoldPose;
  message_ = "hold the " + pose_ + " still for " + seconds(config_.hold_s);
  start_ns_ = stamp_ns != 0 ? std::optional<std::int64_t>(stamp_ns) : std::nullopt;
  window_start_ns_.reset();
  heading_cos_ = heading_sin_ = 0.0;
  bends_seen_ = 0;
  return std::nullopt;
}

bool PoseCalibrator::fail(std::string why) {
  phase_ = CalibrationPhase::kFailed;
  message_ = std::move(why);
  return true;
}

bool PoseCalibrator::observe(std::int64_t stamp_ns, std::span<const SensorReading> sensors) {
  if (!active()) return false;
  // Started before any sensor streamed: the time-out counts from the first look.
  if (!start_ns_) start_ns_ = stamp_ns;
  if (filters::stamp_difference_s(stamp_ns, *start_ns_) > config_.timeout_s) {
    return fail(phase_ == CalibrationPhase::kHoldPose
                    ? "timed out: the " + pose_ + " was not held still for " + seconds(config_.hold_s) +
                          " with every sensor streaming"
                    : "timed out: no knee or elbow bent by " + degrees(config_.bend_deg) + " after the pose");
  }
  if (phase_ == CalibrationPhase::kHoldPose) {
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      if (!sensors[i].ready) {
        window_start_ns_.reset();
        message_ = "waiting for sensor '" + sensors_[i] + "' to stream";
        return false;
      }
    }
    return observe_hold(stamp_ns, sensors);
  }
  return observe_bend(sensors);
}

bool PoseCalibrator::observe_hold(std::int64_t stamp_ns, std::span<const SensorReading> sensors) {
  bool still = window_start_ns_.has_value();
  for (std::size_t i = 0; still && i < sensors.size(); ++i) {
    still = filters::angle_between(sensors[i].q_StoE, window_first_[i]) <= config_.still_deg * kDeg;
  }
  if (!still) {
    window_start_ns_ = stamp_ns;
    window_first_.clear();
    for (const auto& s : sensors) window_first_.push_back(s.q_StoE);
    window_sum_.assign(sensors.size(), Eigen::Vector4d::Zero());
    message_ = "hold the " + pose_ + " still for " + seconds(config_.hold_s);
  }
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    // q and −q are one rotation: sum them on the side of the window's first sample.
    const filters::Quat& q = sensors[i].q_StoE;
    window_sum_[i] += q.dot(window_first_[i]) >= 0.0 ? q : Eigen::Vector4d(-q);
  }
  if (filters::stamp_difference_s(stamp_ns, *window_start_ns_) < config_.hold_s) return false;
  q_StoE_pose_.clear();
  for (const auto& sum : window_sum_) q_StoE_pose_.push_back(sum.normalized());
  if (hinges_.empty()) {
    // No hinge to tell forward: take the root sensor's x axis as the subject's forward direction.
    const Eigen::Vector3d x_E = filters::rotate(q_StoE_pose_[0], Eigen::Vector3d(Eigen::Vector3d::UnitX()));
    return finish(std::atan2(x_E.y(), x_E.x()));
  }
  phase_ = CalibrationPhase::kAwaitBend;
  message_ = "pose captured: now bend the knees (walk a few steps or squat)";
  return true;
}

bool PoseCalibrator::observe_bend(std::span<const SensorReading> sensors) {
  for (const Hinge& h : hinges_) {
    if (!sensors[h.segment].ready || !sensors[h.parent].ready) continue;
    // Each sensor's rotation since the pose, in the earth frame; the mountings cancel out.
    const auto since_pose = [&](std::size_t i) {
      return filters::quat_mul(sensors[i].q_StoE, filters::quat_conj(q_StoE_pose_[i]));
    };
    const filters::Quat relative =
        filters::quat_mul(filters::quat_conj(since_pose(h.parent)), since_pose(h.segment));
    const Eigen::Vector3d r_E = filters::rotation_vector(relative);
    if (r_E.norm() < config_.bend_deg * kDeg) continue;
    // r_E is the pose's hinge axis turned by the heading: accumulate the angle from one to the other,
    // weighted by how horizontal both are and by the bend (a larger one has a better-defined axis).
    const Eigen::Vector3d axis_B = filters::rotate(q_pose_B_[h.parent], h.axis_B);
    heading_cos_ += axis_B.x() * r_E.x() + axis_B.y() * r_E.y();
    heading_sin_ += axis_B.x() * r_E.y() - axis_B.y() * r_E.x();
    ++bends_seen_;
  }
  if (bends_seen_ < kBendsNeeded) return false;
  return finish(std::atan2(heading_sin_, heading_cos_));
}

bool PoseCalibrator::finish(double heading_rad) {
  result_ = Calibration{pose_, heading_rad, {}};
  const filters::Quat q_heading = filters::yaw_rotation(heading_rad);
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    // In the pose the segment is at q_heading ⊗ q_pose_B; the sensor was at q_StoE_pose.
    const filters::Quat q_SegToE = filters::quat_mul(q_heading, q_pose_B_[i]);
    result_.mountings[sensors_[i]] =
        filters::canonical(filters::quat_mul(filters::quat_conj(q_SegToE), q_StoE_pose_[i]));
  }
  phase_ = CalibrationPhase::kDone;
  message_ = "calibrated in the " + pose_;
  return true;
}

}  // namespace mocap::server
