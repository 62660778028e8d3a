// SPDX-License-Identifier: MIT
// PoseCalibrator on exact sensor orientations q_StoE = q_SegToE ⊗ q_StoSeg: from the simulator's actor
// and its random mountings, or from a synthetic body. With perfect data the heading and every mounting
// are recovered to rounding, whichever way the subject faces.
#include "mocap/server/pose_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "body_truth.hpp"
#include "mocap/clients/imu_simulator.hpp"
#include "quat_matchers.hpp"

namespace mocap::server {
namespace {

using test::kDegToRad;
using test::Quat;

std::int64_t ns(double t_s) { return std::llround(t_s * 1e9); }

/// One observation of the calibrator.
struct Step {
  double t_s;
  CalibrationPhase phase;  ///< after the observation
  std::string message;
};

/// Segment orientations (segment → earth), indexed like the skeleton's segments, at t_s.
using BodyAt = std::function<std::vector<Quat>(double t_s)>;
/// Whether sensor i streams at t_s.
using ReadyAt = std::function<bool(std::size_t i, double t_s)>;

/// Observes `cal` every `period_ns` from t0_s to t1_s with each sensor at q_SegToE ⊗ mounting; stops after
/// the calibration ends (kDone or kFailed).
std::vector<Step> drive(PoseCalibrator& cal, const BodyAt& body, const std::vector<Quat>& mountings,
                        double t0_s, double t1_s, std::int64_t period_ns, const ReadyAt& ready = {}) {
  std::vector<Step> steps;
  for (std::int64_t stamp = ns(t0_s); stamp <= ns(t1_s); stamp += period_ns) {
    const double t = static_cast<double>(stamp) * 1e-9;
    const std::vector<Quat> q_SegToE = body(t);
    std::vector<SensorReading> sensors;
    for (std::size_t i = 0; i < q_SegToE.size(); ++i) {
      sensors.push_back({test::hamilton(q_SegToE[i], mountings[i]), !ready || ready(i, t)});
    }
    const bool was_active = cal.active();
    cal.observe(stamp, sensors);
    steps.push_back({t, cal.phase(), cal.message()});
    if (was_active && !cal.active()) break;
  }
  return steps;
}

/// When `phase` was first reached, if at all.
std::optional<double> first_time(const std::vector<Step>& steps, CalibrationPhase phase) {
  for (const auto& s : steps) {
    if (s.phase == phase) return s.t_s;
  }
  return std::nullopt;
}

/// Heading and mountings equal the truth (mountings by sensor id, in segment order).
void expect_result(const PoseCalibrator& cal, const SkeletonConfig& skeleton, double heading_rad,
                   const std::vector<Quat>& mountings, double tol) {
  ASSERT_EQ(cal.phase(), CalibrationPhase::kDone) << cal.message();
  const Calibration& c = cal.result();
  EXPECT_NEAR(test::wrap_angle(c.heading_rad - heading_rad), 0.0, tol)
      << "heading " << c.heading_rad << " rad, expected " << heading_rad;
  ASSERT_EQ(c.mountings.size(), skeleton.segments.size());
  for (std::size_t i = 0; i < skeleton.segments.size(); ++i) {
    const auto it = c.mountings.find(skeleton.segments[i].sensor);
    ASSERT_NE(it, c.mountings.end()) << skeleton.segments[i].sensor;
    EXPECT_LE(test::rotation_angle(it->second, mountings[i]), tol) << skeleton.segments[i].sensor;
  }
}

// ---- the simulator's actor, N-pose, heading from the knees and elbows while walking ----

class SimulatedActor : public ::testing::TestWithParam<double> {};

TEST_P(SimulatedActor, RecoversHeadingAndMountingsWhileWalking) {
  const double heading = GetParam() * kDegToRad;
  const ServerConfig config = test::full_body_config();
  const clients::BodyMotion body({.heading_rad = heading, .lengths = {}});
  std::vector<std::pair<std::string, std::size_t>> ids;
  for (const auto& seg : config.actors.front().skeleton.segments) {
    ids.emplace_back(seg.sensor, *clients::BodyMotion::segment_index(seg.name));
  }
  clients::ImuSimulatorParams sim_params;
  sim_params.seed = 1000 + static_cast<std::uint64_t>(GetParam() + 360.0);
  const clients::ImuSimulator sim(body, ids, sim_params);
  std::vector<Quat> mountings;
  for (const auto& s : sim.sensors()) mountings.push_back(s.q_StoSeg);

  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  EXPECT_EQ(cal.phase(), CalibrationPhase::kNone);
  const BodyAt truth = [&](double t) {
    return test::body_truth(body, config.actors.front().skeleton, t).q_SegToE;
  };
  const std::int64_t period = 16'666'667;  // 60 Hz
  // Sensors stream from 1 s; nothing happens before start().
  for (const Step& s : drive(cal, truth, mountings, 1.0, 1.49, period))
    EXPECT_EQ(s.phase, CalibrationPhase::kNone);
  ASSERT_EQ(cal.start("", ns(1.5)), std::nullopt);
  EXPECT_EQ(cal.phase(), CalibrationPhase::kHoldPose);
  const auto steps = drive(cal, truth, mountings, 1.5, 8.0, period);

  // The pose is captured during the still N-pose (0 s – 5 s), the heading once the legs move.
  const auto captured = first_time(steps, CalibrationPhase::kAwaitBend);
  ASSERT_TRUE(captured.has_value());
  EXPECT_NEAR(*captured, 2.5, 0.02);
  const auto done = first_time(steps, CalibrationPhase::kDone);
  ASSERT_TRUE(done.has_value()) << "not done by 8 s: " << cal.message();
  EXPECT_GT(*done, 5.0);
  EXPECT_EQ(clients::BodyMotion::phase(*done), "walking in place");
  EXPECT_EQ(cal.result().pose, "npose");
  expect_result(cal, config.actors.front().skeleton, heading, mountings, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Headings, SimulatedActor, ::testing::Values(-170.0, -45.0, 10.0, 135.0));

// ---- T-pose: arms out sideways, then the knees bend ----

/// The T-pose's segment orientations in the body frame, written out from config/full_body.yaml's tpose
/// ("upper_arm_l: [90, 0, 0]" is roll 90° about forward): left arm +90°, right arm −90°.
std::vector<Quat> tpose_body_frame(const SkeletonConfig& skeleton) {
  std::vector<Quat> out;
  for (const auto& seg : skeleton.segments) {
    const bool left = seg.name == "upper_arm_l" || seg.name == "forearm_l" || seg.name == "hand_l";
    const bool right = seg.name == "upper_arm_r" || seg.name == "forearm_r" || seg.name == "hand_r";
    out.push_back(left    ? test::rot_x(90.0 * kDegToRad)
                  : right ? test::rot_x(-90.0 * kDegToRad)
                          : Quat(1, 0, 0, 0));
  }
  return out;
}

ServerConfig full_body_in_tpose() {
  std::string text = test::full_body_text();
  const std::string npose = "pose: npose";
  const auto at = text.find(npose);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, npose.size(), "pose: tpose");
  ServerConfig config = load_config_text(text, "full_body_tpose.yaml");
  EXPECT_EQ(config.actors.front().calibration.pose, "tpose");
  return config;
}

class TPose : public ::testing::TestWithParam<double> {};

TEST_P(TPose, RecoversHeadingAndMountingsFromBentKnees) {
  const double heading = GetParam() * kDegToRad;
  const ServerConfig config = full_body_in_tpose();
  const auto& skeleton = config.actors.front().skeleton;
  const std::vector<Quat> pose_B = tpose_body_frame(skeleton);
  const std::size_t shank_l = test::segment_index(skeleton, "shank_l");
  const std::size_t shank_r = test::segment_index(skeleton, "shank_r");
  // Still until 3 s, then both knees flex to 40° over 1 s (the shank swings back about +y).
  const BodyAt body = [&](double t) {
    const double knee = 40.0 * kDegToRad * std::clamp(t - 3.0, 0.0, 1.0);
    std::vector<Quat> q;
    for (std::size_t i = 0; i < pose_B.size(); ++i) {
      q.push_back(test::hamilton(test::rot_z(heading), pose_B[i]));
      if (i == shank_l || i == shank_r) q.back() = test::hamilton(q.back(), test::rot_y(knee));
    }
    return q;
  };
  const std::vector<Quat> mountings = test::random_unit_quats(skeleton.segments.size(), 31);
  PoseCalibrator cal(skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(0.5)), std::nullopt);
  EXPECT_NE(cal.message().find("tpose"), std::string::npos) << cal.message();
  const auto steps = drive(cal, body, mountings, 0.5, 6.0, 16'666'667);
  const auto captured = first_time(steps, CalibrationPhase::kAwaitBend);
  ASSERT_TRUE(captured.has_value());
  EXPECT_NEAR(*captured, 1.5, 0.02);
  const auto done = first_time(steps, CalibrationPhase::kDone);
  ASSERT_TRUE(done.has_value()) << cal.message();
  EXPECT_GT(*done, 3.0);  // not before a knee bent past bend_deg (20°: at 3.5 s)
  EXPECT_EQ(cal.result().pose, "tpose");
  expect_result(cal, skeleton, heading, mountings, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Headings, TPose, ::testing::Values(-120.0, 0.0, 75.0, 179.0));

// ---- small skeleton: pelvis → thigh → shank, for the rules of the hold, the wait and the timeout ----

/// The calibrations below start at 1 s, a sensor clock as the simulator's (its stamps start there).
ServerConfig leg(bool with_hinge, double timeout_s = 30.0) {
  return load_config_text(R"(
skeleton:
  segments:
    - { name: pelvis, sensor: imu-pelvis, length: 0.1 }
    - { name: thigh, sensor: imu-thigh, parent: pelvis, length: 0.45, direction: down, offset: [0, 0.09, 0] }
    - { name: shank, sensor: imu-shank, parent: thigh, length: 0.43 }
calibration:
  hold_s: 1.0
  still_deg: 3.0
  bend_deg: 20.0
  timeout_s: )" + std::to_string(timeout_s) +
                              "\n" + (with_hinge ? "  hinges: { shank: [0, 1, 0] }\n" : ""),
                          "leg.yaml");
}

constexpr std::int64_t k50Hz = 20'000'000;  // exact in ns, so hold boundaries fall on samples

/// Standing still facing `heading`; from `step_at` on the thigh is turned a further `step_deg` about
/// forward and stays there.
BodyAt standing(double heading, double step_at = 1e9, double step_deg = 0.0) {
  return [=](double t) {
    const Quat facing = test::rot_z(heading);
    const Quat thigh =
        t >= step_at - 1e-9 ? test::hamilton(facing, test::rot_x(step_deg * kDegToRad)) : facing;
    return std::vector<Quat>{facing, thigh, facing};
  };
}

TEST(PoseCalibration, StillPoseHeldForHoldSecondsEndsTheHold) {
  const ServerConfig config = leg(false);
  const auto mountings = test::random_unit_quats(3, 41);
  // Control for the test below: no motion, done exactly hold_s after the start.
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(1.0)), std::nullopt);
  const auto steps = drive(cal, standing(0.7), mountings, 1.0, 4.0, k50Hz);
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kDone).value_or(-1.0), 2.0, 1e-9);
  // A rotation below still_deg (2° < 3°) is still: the window goes on.
  PoseCalibrator small(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(small.start("", ns(1.0)), std::nullopt);
  const auto small_steps = drive(small, standing(0.7, 1.6, 2.0), mountings, 1.0, 4.0, k50Hz);
  EXPECT_NEAR(first_time(small_steps, CalibrationPhase::kDone).value_or(-1.0), 2.0, 1e-9);
}

TEST(PoseCalibration, MotionDuringTheHoldRestartsTheWindow) {
  const ServerConfig config = leg(false);
  const auto mountings = test::random_unit_quats(3, 42);
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(1.0)), std::nullopt);
  // The thigh turns 5° (> still_deg = 3°) at 1.6 s: the hold starts again there and ends at 2.6 s.
  const auto steps = drive(cal, standing(0.7, 1.6, 5.0), mountings, 1.0, 4.0, k50Hz);
  for (const Step& s : steps) {
    if (s.t_s >= 2.6 - 1e-9) break;
    EXPECT_EQ(s.phase, CalibrationPhase::kHoldPose) << "at " << s.t_s << " s";
    EXPECT_NE(s.message.find("hold"), std::string::npos) << s.message;
  }
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kDone).value_or(-1.0), 2.6, 1e-9);
  // The pose is the one held after the motion: the thigh's mounting takes in the 5°, relative to the
  // root's (both are conj(q_heading) ⊗ q_StoE with the same heading).
  const auto& m = cal.result().mountings;
  const Quat root_expected = m.at("imu-pelvis");
  const Quat thigh_from_root = test::hamilton(test::hamilton(root_expected, test::conjugate(mountings[0])),
                                              test::hamilton(test::rot_x(5.0 * kDegToRad), mountings[1]));
  EXPECT_LE(test::rotation_angle(m.at("imu-thigh"), thigh_from_root), 1e-9);
}

TEST(PoseCalibration, NotReadySensorKeepsItWaitingAndIsNamed) {
  const ServerConfig config = leg(false);
  const auto mountings = test::random_unit_quats(3, 43);
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(1.0)), std::nullopt);
  // The shank's sensor streams from 3 s only.
  const ReadyAt ready = [](std::size_t i, double t) { return i != 2 || t >= 3.0 - 1e-9; };
  const auto steps = drive(cal, standing(-1.2), mountings, 1.0, 6.0, k50Hz, ready);
  for (const Step& s : steps) {
    if (s.t_s >= 3.0 - 1e-9) break;
    EXPECT_EQ(s.phase, CalibrationPhase::kHoldPose) << "at " << s.t_s << " s";
    EXPECT_NE(s.message.find("'imu-shank'"), std::string::npos) << s.message;
  }
  // Held still for hold_s from the moment every sensor streams.
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kDone).value_or(-1.0), 4.0, 1e-9);
}

TEST(PoseCalibration, NoBendBeforeTheTimeoutFails) {
  const ServerConfig config = leg(true, 5.0);
  const auto mountings = test::random_unit_quats(3, 44);
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(10.0)), std::nullopt);
  const auto steps = drive(cal, standing(2.0), mountings, 10.0, 20.0, k50Hz);
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kAwaitBend).value_or(-1.0), 11.0, 1e-9);
  // The first look later than timeout_s after the start.
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kFailed).value_or(-1.0), 15.02, 1e-9);
  EXPECT_EQ(cal.phase(), CalibrationPhase::kFailed);
  EXPECT_FALSE(cal.active());
  EXPECT_NE(cal.message().find("timed out"), std::string::npos) << cal.message();
  EXPECT_NE(cal.message().find("bent"), std::string::npos) << cal.message();
  // Ended: further looks change nothing.
  const std::vector<SensorReading> sensors(3, SensorReading{Quat(1, 0, 0, 0), true});
  EXPECT_FALSE(cal.observe(ns(21.0), sensors));
  EXPECT_EQ(cal.phase(), CalibrationPhase::kFailed);
}

TEST(PoseCalibration, PoseNeverHeldBeforeTheTimeoutFails) {
  const ServerConfig config = leg(true, 2.0);
  const auto mountings = test::random_unit_quats(3, 45);
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(1.0)), std::nullopt);
  const ReadyAt never_thigh = [](std::size_t i, double) { return i != 1; };
  const auto steps = drive(cal, standing(0.0), mountings, 1.0, 5.0, k50Hz, never_thigh);
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kFailed).value_or(-1.0), 3.02, 1e-9);
  EXPECT_NE(cal.message().find("timed out"), std::string::npos) << cal.message();
  EXPECT_NE(cal.message().find("npose"), std::string::npos) << cal.message();
}

TEST(PoseCalibration, UnknownPoseIsRefusedNamingTheKnownOnes) {
  const ServerConfig config = test::full_body_config();
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  const auto error = cal.start("splits", 0);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("'splits'"), std::string::npos) << *error;
  EXPECT_NE(error->find("npose"), std::string::npos) << *error;
  EXPECT_NE(error->find("tpose"), std::string::npos) << *error;
  EXPECT_EQ(cal.phase(), CalibrationPhase::kNone);
  EXPECT_FALSE(cal.active());
  EXPECT_EQ(cal.start("tpose", 0), std::nullopt);
  EXPECT_EQ(cal.phase(), CalibrationPhase::kHoldPose);
  EXPECT_NE(cal.message().find("tpose"), std::string::npos) << cal.message();
}

// Without hinges forward is the root sensor's x axis, levelled. With q_StoSeg(root) = rot_z(α) ⊗ rot_x(β)
// that axis points along the subject's heading ψ turned by α, whatever β: heading ψ + α, the root's
// mounting rot_x(β) and every other one rot_z(−α) ⊗ its truth.
TEST(PoseCalibration, WithoutHingesTheRootSensorsXAxisIsForward) {
  const ServerConfig config = leg(false);
  ASSERT_TRUE(config.actors.front().calibration.hinges.empty());
  const double psi = 25.0 * kDegToRad;
  const double alpha = 50.0 * kDegToRad;
  const double beta = 70.0 * kDegToRad;
  std::vector<Quat> mountings = test::random_unit_quats(3, 46);
  mountings[0] = test::hamilton(test::rot_z(alpha), test::rot_x(beta));
  PoseCalibrator cal(config.actors.front().skeleton, config.actors.front().calibration);
  ASSERT_EQ(cal.start("", ns(1.0)), std::nullopt);
  const auto steps = drive(cal, standing(psi), mountings, 1.0, 4.0, k50Hz);
  EXPECT_FALSE(first_time(steps, CalibrationPhase::kAwaitBend).has_value());
  EXPECT_NEAR(first_time(steps, CalibrationPhase::kDone).value_or(-1.0), 2.0, 1e-9);
  std::vector<Quat> expected = {test::rot_x(beta), test::hamilton(test::rot_z(-alpha), mountings[1]),
                                test::hamilton(test::rot_z(-alpha), mountings[2])};
  expect_result(cal, config.actors.front().skeleton, psi + alpha, expected, 1e-9);
}

}  // namespace
}  // namespace mocap::server
