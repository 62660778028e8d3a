// SPDX-License-Identifier: MIT
// Motion through space. First the simulator's walks against their own definition (a foot in stance stands
// still, the pelvis walks the path, the legs reach the footprints), then the root estimator (FootTracker,
// RootMotion) against that truth: IMU readings from the simulator, orientations from the truth, so that
// these tests see the estimator's own errors. bench/root (mocap-bench-root) runs the whole chain with the
// orientation filters on other seeds and prints the figures.
#include "mocap/filters/root_motion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mocap/clients/body_motion.hpp"
#include "mocap/clients/imu_simulator.hpp"
#include "mocap/clients/locomotion.hpp"
#include "mocap/filters/quaternion.hpp"

namespace mocap::clients {
namespace {

using filters::Quat;
using filters::quat_mul;

const std::size_t kFoot[2] = {*BodyMotion::segment_index("foot_l"), *BodyMotion::segment_index("foot_r")};
const std::size_t kPelvis = *BodyMotion::segment_index("pelvis");

BodyMotion walker(Move path, double heading_rad = 0.4) {
  return BodyMotion({.heading_rad = heading_rad, .lengths = {}, .warmup_s = 1.0, .move = path});
}

/// The foot's midpoint: the point each test and the estimator pin (any point of the foot stands in stance).
Eigen::Vector3d foot_point_E(const BodyMotion& body, const std::vector<SegmentPose>& poses,
                             std::size_t side) {
  const auto& foot = poses[kFoot[side]];
  return foot.p_E + filters::rotate(foot.q_SegToE, Eigen::Vector3d(0.5 * body.bone_Seg(kFoot[side])));
}

TEST(Locomotion, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const Move path : kMoves) {
    Move parsed = Move::kStraight;
    ASSERT_TRUE(parse_move(move_name(path), parsed));
    EXPECT_EQ(parsed, path);
  }
  Move parsed = Move::kCircle;
  EXPECT_FALSE(parse_move("Straight", parsed));
  EXPECT_FALSE(parse_move("", parsed));
  EXPECT_EQ(parsed, Move::kCircle);
}

// The truth is built from footprints: check it from the outside, by the segment poses BodyMotion reports.
TEST(Locomotion, StanceFeetStandStillThePelvisWalksThePathAndTheLegsReach) {
  for (const Move path : kMoves) {
    SCOPED_TRACE(std::string(move_name(path)));
    const BodyMotion body = walker(path);
    const Locomotion& walk = *body.locomotion();
    constexpr double dt = 0.005;
    auto previous = body.poses(0.0);
    auto previous_contacts = *body.contacts(0.0);
    double walked = 0.0;
    double max_stance_motion = 0.0;
    std::array<int, 2> landings{};
    int flight_samples = 0;  // both feet off the floor
    double lowest_pelvis = previous[kPelvis].p_E.z();
    double highest_pelvis = lowest_pelvis;
    double highest_stance_ankle = 0.0;
    double worst_off_stair = 0.0;  // a standing ankle's height off a whole number of stair rises
    double top_speed = 0.0;        // of the pelvis, horizontal
    double highest_ankle = 0.0;
    for (double t = dt; t < walk.end_s() + 1.0; t += dt) {
      const auto poses = body.poses(t);
      const auto contacts = *body.contacts(t);
      const auto located = walk.at(t);
      for (std::size_t side = 0; side < 2; ++side) {
        // The leg's forward kinematics end on the footprint.
        ASSERT_LT((poses[kFoot[side]].p_E - located.ankle_E[side]).norm(), 1e-9) << t;
        if (contacts[side] && !previous_contacts[side]) ++landings[side];
        if (contacts[side] && previous_contacts[side]) {
          max_stance_motion =
              std::max(max_stance_motion,
                       (foot_point_E(body, poses, side) - foot_point_E(body, previous, side)).norm());
          max_stance_motion =
              std::max(max_stance_motion,
                       filters::angle_between(poses[kFoot[side]].q_SegToE, previous[kFoot[side]].q_SegToE));
        }
      }
      if (!contacts[0] && !contacts[1]) ++flight_samples;
      highest_ankle = std::max({highest_ankle, located.ankle_E[0].z(), located.ankle_E[1].z()});
      lowest_pelvis = std::min(lowest_pelvis, poses[kPelvis].p_E.z());
      highest_pelvis = std::max(highest_pelvis, poses[kPelvis].p_E.z());
      for (std::size_t side = 0; side < 2; ++side) {
        if (!contacts[side]) continue;
        const double floor = located.ankle_E[side].z() - walk.at(0.0).ankle_E[side].z();
        highest_stance_ankle = std::max(highest_stance_ankle, floor);
        const double rises = floor / Locomotion::kStairRiseM;
        worst_off_stair = std::max(worst_off_stair, std::abs(rises - std::round(rises)));
      }
      const double step = (poses[kPelvis].p_E - previous[kPelvis].p_E).head<2>().norm();
      walked += step;
      top_speed = std::max(top_speed, step / dt);
      previous = poses;
      previous_contacts = contacts;
    }
    EXPECT_LT(max_stance_motion, 1e-7);  // m and rad; angle_between's acos resolves 1.5e-8 rad near 0
    EXPECT_EQ(previous_contacts, (std::array<bool, 2>{true, true}));  // standing at the end
    const auto start = body.poses(0.0)[kPelvis].p_E;
    const auto end = previous[kPelvis].p_E;
    const double standing_height = start.z();
    EXPECT_NEAR(end.z(), standing_height, 1e-9);
    // Where the move ends, and what it does on the way.
    const auto ends_along = [&](double distance_m, double direction_rad) {
      EXPECT_NEAR((end - start).head<2>().norm(), distance_m, 1e-6);
      EXPECT_NEAR(std::atan2(end.y() - start.y(), end.x() - start.x()), direction_rad, 1e-9);
    };
    switch (path) {
      case Move::kStraight:
        ends_along(20.0, 0.4);
        break;
      case Move::kRun:
        ends_along(30.0, 0.4);
        EXPECT_GT(flight_samples, 100);     // two flight phases per stride, about 0.1 s each
        EXPECT_NEAR(top_speed, 3.0, 0.02);  // at cruising: a whole number of strides makes it 2.99
        break;
      case Move::kSideSteps:
        ends_along(5.0, 0.4 - std::numbers::pi / 2.0);  // to the right of its heading
        break;
      case Move::kStairs:
        ends_along(walk.path_length_m(), 0.4);
        EXPECT_NEAR(highest_stance_ankle, 10 * Locomotion::kStairRiseM, 1e-9);
        EXPECT_LT(worst_off_stair, 1e-9);
        break;
      default:
        EXPECT_LT((end - start).head<2>().norm(), 1e-6);  // back where it started
        break;
    }
    if (path == Move::kJump) {
      EXPECT_NEAR(highest_ankle - walk.at(0.0).ankle_E[0].z(), Locomotion::kJumpHeightM, 1e-3);
      EXPECT_LT(highest_pelvis - standing_height, Locomotion::kJumpHeightM);  // it takes off crouched
      EXPECT_GT(flight_samples, 80);                                          // 0.45 s off the floor
    } else {
      EXPECT_EQ(flight_samples > 0, path == Move::kRun);
    }
    if (path == Move::kSit) {
      EXPECT_NEAR(lowest_pelvis, Locomotion::kSeatHeightM + Locomotion::kSeatedHipsAboveSeatM, 1e-9);
    } else {
      EXPECT_NEAR(walked, walk.path_length_m(), 1e-3 * walk.path_length_m() + 1e-9);
    }
    if (path == Move::kStraight || path == Move::kCircle || path == Move::kStadium) {
      const double strides = walk.path_length_m() / 0.95;
      EXPECT_GE(landings[0] + landings[1], static_cast<int>(strides * 2 * 0.9));
    }
  }
}

TEST(Locomotion, AFootSensorInStanceReadsGravityOnly) {
  const BodyMotion body = walker(Move::kCircle);
  ImuSimulatorParams params;
  params.noise = ImuNoise::none();
  ImuSimulator sim(body, {{"l", kFoot[0]}, {"r", kFoot[1]}}, params);
  int stance_samples = 0;
  double max_gyro = 0.0;
  double max_force_error = 0.0;
  double max_swing_gyro = 0.0;
  for (SimulatedTick tick = sim.next(); tick.t_s < body.locomotion()->end_s(); tick = sim.next()) {
    // Inside a stance (10 ms from its edges, where the finite differences reach across them).
    const auto before = *body.contacts(tick.t_s - 0.01);
    const auto now = *body.contacts(tick.t_s);
    const auto after = *body.contacts(tick.t_s + 0.01);
    for (std::size_t side = 0; side < 2; ++side) {
      const auto& sample = tick.samples[side];
      if (before[side] && now[side] && after[side]) {
        ++stance_samples;
        max_gyro = std::max(max_gyro, sample.gyr_S.norm());
        max_force_error = std::max(max_force_error, std::abs(sample.acc_S.norm() - params.gravity));
      } else if (!now[side]) {
        max_swing_gyro = std::max(max_swing_gyro, sample.gyr_S.norm());
      }
    }
  }
  EXPECT_GT(stance_samples, 3000);
  EXPECT_LT(max_gyro, 1e-5);
  EXPECT_LT(max_force_error, 1e-4);
  EXPECT_GT(max_swing_gyro, 2.0);  // a swing is seen: the detector has something to tell apart
}

/// Runs a walk through the estimator with the simulator's noisy readings and the true orientations.
struct WalkRun {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> truth_root, estimated_root;
  std::vector<std::array<Eigen::Vector3d, 2>> estimated_feet;  ///< the output's foot points, body mode
  std::vector<std::array<bool, 2>> truth_contacts;
};

enum class Mode { kBody, kFeetOnly };

WalkRun run_walk(Move path, Mode mode, std::uint64_t seed) {
  const BodyMotion body = walker(path);
  ImuSimulatorParams params;
  params.seed = seed;
  ImuSimulator sim(body, {{"l", kFoot[0]}, {"r", kFoot[1]}}, params);
  filters::RootMotion root;
  WalkRun run;
  double last_t = 0.0;
  bool first = true;
  for (SimulatedTick tick = sim.next(); tick.t_s < body.locomotion()->end_s() + 1.0; tick = sim.next()) {
    const double dt = first ? 0.0 : tick.t_s - last_t;
    last_t = tick.t_s;
    for (std::size_t side = 0; side < 2; ++side) {
      const Quat q_StoE = quat_mul(tick.truth[kFoot[side]].pose.q_SegToE, sim.sensors()[side].q_StoSeg);
      root.update_foot(side, tick.samples[side].gyr_S, tick.samples[side].acc_S, q_StoE, dt);
    }
    std::vector<SegmentPose> poses(tick.truth.size());
    for (std::size_t i = 0; i < poses.size(); ++i) poses[i] = tick.truth[i].pose;
    const Eigen::Vector3d truth_root = poses[kPelvis].p_E;
    if (first)
      root.reset(mode == Mode::kBody
                     ? truth_root
                     : Eigen::Vector3d(0.5 * (foot_point_E(body, poses, 0) + foot_point_E(body, poses, 1))));
    first = false;
    std::array<std::optional<Eigen::Vector3d>, 2> r_E;
    for (std::size_t side = 0; side < 2; ++side) r_E[side] = foot_point_E(body, poses, side) - truth_root;
    if (mode == Mode::kBody) {
      root.update_body(r_E, dt);
      run.truth_root.push_back(truth_root);
      run.estimated_feet.push_back({root.state().p_E + *r_E[0], root.state().p_E + *r_E[1]});
    } else {
      root.update_feet_only({true, true}, dt);
      run.truth_root.push_back(0.5 * (foot_point_E(body, poses, 0) + foot_point_E(body, poses, 1)));
    }
    run.t.push_back(tick.t_s);
    run.estimated_root.push_back(root.state().p_E);
    run.truth_contacts.push_back(*body.contacts(tick.t_s));
  }
  return run;
}

TEST(RootMotion, BodyModeWalksTheDistanceAndKeepsTheStanceFootStill) {
  for (const Move path : {Move::kStraight, Move::kCircle}) {
    SCOPED_TRACE(std::string(move_name(path)));
    const WalkRun run = run_walk(path, Mode::kBody, 3);
    const double truth = (run.truth_root.back() - run.truth_root.front()).head<2>().norm();
    const double estimate = (run.estimated_root.back() - run.estimated_root.front()).head<2>().norm();
    if (path == Move::kStraight) {
      EXPECT_NEAR(estimate, truth, 0.02 * truth);
    }
    EXPECT_NEAR(horizontal_length(run.estimated_root), horizontal_length(run.truth_root),
                0.02 * horizontal_length(run.truth_root));
    // Foot skating: the horizontal speed of the output's foot while the truth has it in stance.
    std::vector<double> skating;
    for (std::size_t i = 1; i < run.t.size(); ++i) {
      for (std::size_t side = 0; side < 2; ++side) {
        if (!run.truth_contacts[i][side] || !run.truth_contacts[i - 1][side]) continue;
        skating.push_back((run.estimated_feet[i][side] - run.estimated_feet[i - 1][side]).head<2>().norm() /
                          (run.t[i] - run.t[i - 1]));
      }
    }
    std::sort(skating.begin(), skating.end());
    EXPECT_LT(skating[skating.size() / 2], 0.01);
    EXPECT_LT(skating[skating.size() * 95 / 100], 0.05);
  }
}

TEST(RootMotion, FeetOnlyModeClosesTheStadiumLoop) {
  const WalkRun run = run_walk(Move::kStadium, Mode::kFeetOnly, 4);
  const double distance = horizontal_length(run.truth_root);
  ASSERT_GT(distance, 50.0);
  const double end_error = (run.estimated_root.back() - run.truth_root.back()).norm();
  EXPECT_LT(end_error, 0.0025 * distance) << end_error << " m after " << distance << " m";
}

TEST(FootTracker, ARepeatedStampMovesNothingAndAStillFootStands) {
  filters::FootTracker foot;
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d gravity(0.0, 0.0, filters::kStandardGravity);
  for (int i = 0; i < 10; ++i) foot.update(Eigen::Vector3d::Zero(), gravity, level, 0.01);
  EXPECT_TRUE(foot.state().stance);
  // A kick: the foot swings; a sample with dt = 0 between two swing samples adds nothing.
  foot.update(Eigen::Vector3d(0.0, 3.0, 0.0), gravity + Eigen::Vector3d(5.0, 0.0, 0.0), level, 0.01);
  ASSERT_FALSE(foot.state().stance);
  const auto before = foot.state();
  foot.update(Eigen::Vector3d(0.0, 3.0, 0.0), gravity + Eigen::Vector3d(5.0, 0.0, 0.0), level, 0.0);
  EXPECT_EQ(foot.state().p_E, before.p_E);
  EXPECT_EQ(foot.state().v_E, before.v_E);
}

// A push-off along the floor: the specific force tilts while its length stays near g, so | |a| − g | alone
// would call the first samples still and lose them; the linear acceleration does not. The swing's track
// must hold all of the motion, and the velocity must be exactly what was integrated (no reset in between).
TEST(FootTracker, ALiftOffAlongTheFloorCountsFromItsFirstSample) {
  filters::FootTracker foot;
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const double g = filters::kStandardGravity;
  const Eigen::Vector3d standing(0.0, 0.0, g);
  for (int i = 0; i < 10; ++i) foot.update(Eigen::Vector3d::Zero(), standing, level, 0.01);
  ASSERT_TRUE(foot.state().stance);
  // 4 m/s² forwards, the vertical part lowered so that |a| stays within 0.1 m/s² of g: no rotation.
  const Eigen::Vector3d pushing(4.0, 0.0, std::sqrt(g * g - 16.0) + 0.1);
  ASSERT_LT(std::abs(pushing.norm() - g), 0.8);  // still by the specific force's length
  for (int i = 0; i < 5; ++i) foot.update(Eigen::Vector3d::Zero(), pushing, level, 0.01);
  const double expected_v = 5 * 0.01 * 4.0;
  // Then it turns: the hysteresis sees the lift-off only now.
  foot.update(Eigen::Vector3d(0.0, 3.0, 0.0), pushing, level, 0.01);
  ASSERT_FALSE(foot.state().stance);
  EXPECT_GT(foot.state().v_E.x(), expected_v);  // the five samples before, and this one
  EXPECT_GT(foot.state().p_E.x(), 0.5 * 4.0 * 0.05 * 0.05);
}

// A foot that lands stands where it landed while the detector confirms the stance (still_s), however large
// the velocity error the swing left; and a still moment within a swing that goes on keeps its motion.
TEST(FootTracker, ALandingFootIsHeldWhileItsStanceIsConfirmed) {
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d standing(0.0, 0.0, filters::kStandardGravity);
  const Eigen::Vector3d spinning(0.0, 3.0, 0.0);
  filters::FootTracker foot;
  // 0.3 s of swing at 2 m/s² forwards: it lands with 0.6 m/s of velocity error.
  for (int i = 0; i < 30; ++i) foot.update(spinning, standing + Eigen::Vector3d(2.0, 0.0, 0.0), level, 0.01);
  ASSERT_FALSE(foot.state().stance);
  const Eigen::Vector3d landed = foot.state().p_E;
  foot.update(Eigen::Vector3d::Zero(), standing, level, 0.01);
  foot.update(Eigen::Vector3d::Zero(), standing, level, 0.01);
  ASSERT_FALSE(foot.state().stance);  // not confirmed yet (still_s = 0.04 s)
  EXPECT_EQ(foot.state().p_E, landed);
  // A swing that goes on after the still moment: what the track moved in it is added back.
  foot.update(spinning, standing, level, 0.01);
  EXPECT_GT(foot.state().p_E.x(), landed.x() + 2 * 0.01 * 0.5);
}

TEST(FootTracker, ASaturatedLandingOrAnEndlessSwingFreezesInsteadOfFlyingAway) {
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d gravity(0.0, 0.0, filters::kStandardGravity);
  const Eigen::Vector3d spinning(0.0, 3.0, 0.0);
  {
    filters::FootTracker foot;
    foot.update(spinning, gravity, level, 0.01);                                 // swing
    foot.update(spinning, Eigen::Vector3d(0.0, 0.0, 16.0 * 9.81), level, 0.01);  // clipped at 16 g
    for (int i = 0; i < 50; ++i) foot.update(spinning, gravity, level, 0.01);
    EXPECT_EQ(foot.state().v_E, Eigen::Vector3d::Zero());
    // Only the swing's first sample moved it: gravity, turned back by half its sample's turn.
    EXPECT_LT(foot.state().p_E.norm(), 1e-5);
    EXPECT_EQ(foot.diagnostics().saturated_samples, 1u);
    // It recovers at the next stance: the swing after it integrates again.
    for (int i = 0; i < 10; ++i) foot.update(Eigen::Vector3d::Zero(), gravity, level, 0.01);
    EXPECT_TRUE(foot.state().stance);
    foot.update(spinning, gravity + Eigen::Vector3d(2.0, 0.0, 0.0), level, 0.01);
    EXPECT_GT(foot.state().v_E.x(), 0.0);
  }
  {
    filters::FootTracker foot;
    // A biased accelerometer that never rests: without the bound the position would grow as t².
    for (int i = 0; i < 1000; ++i)
      foot.update(spinning, gravity + Eigen::Vector3d(0.5, 0.0, 0.0), level, 0.01);
    EXPECT_LT(foot.state().p_E.norm(), 0.5 * 0.5 * 2.5 * 2.5 + 1e-6);
    EXPECT_EQ(foot.diagnostics().frozen_swings, 1u);
  }
}

TEST(RootMotion, AStaleFootHandsOverToTheOtherAndNoFootFreezesThePosition) {
  filters::RootMotion root;
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d gravity(0.0, 0.0, filters::kStandardGravity);
  const Eigen::Vector3d left(0.0, 0.1, -0.9);
  const Eigen::Vector3d right(0.0, -0.1, -0.9);
  for (int i = 0; i < 10; ++i) {
    for (std::size_t f = 0; f < 2; ++f) root.update_foot(f, Eigen::Vector3d::Zero(), gravity, level, 0.01);
    root.update_body({left, right}, 0.01);
  }
  EXPECT_EQ(root.state().source, filters::RootSource::kPinned);
  const Eigen::Vector3d held = root.state().p_E;
  // The left sensor goes stale: the right foot alone holds the root where it was.
  for (int i = 0; i < 10; ++i) root.update_body({std::nullopt, right}, 0.01);
  EXPECT_LT((root.state().p_E - held).norm(), 1e-12);
  // Both stale: frozen, and it says so.
  root.update_body({std::nullopt, std::nullopt}, 0.01);
  EXPECT_EQ(root.state().source, filters::RootSource::kFrozen);
  EXPECT_LT((root.state().p_E - held).norm(), 1e-12);
  root.reset();
  EXPECT_EQ(root.state().p_E, Eigen::Vector3d::Zero());
  root.update_body({left, right}, 0.01);
  EXPECT_EQ(root.state().source, filters::RootSource::kPinned);
  EXPECT_LT(root.state().p_E.norm(), 1e-12);
  // A reset with another chain (a new calibration: the legs 20 cm longer) hangs the root from the feet
  // where that chain puts them, not where the old one had them.
  const Eigen::Vector3d longer(0.0, 0.0, -0.2);
  root.reset();
  for (int i = 0; i < 10; ++i) root.update_body({left + longer, right + longer}, 0.01);
  EXPECT_LT(root.state().p_E.norm(), 1e-12);
}

// One step up: the right foot lands ahead, `rise` higher by the chain (1 cm: a chain error or an uneven
// floor; 17 cm: a stair), the body rises over it, the left foot follows. Small rises keep the level, a stair
// is a new one.
TEST(RootMotion, AFootLandsOnTheLastLevelUnlessItIsAStairAway) {
  const Quat level(1.0, 0.0, 0.0, 0.0);
  const Eigen::Vector3d gravity(0.0, 0.0, filters::kStandardGravity);
  const Eigen::Vector3d swinging(0.0, 3.0, 0.0);
  for (const double rise : {0.01, 0.17}) {
    SCOPED_TRACE(rise);
    filters::RootMotion root;
    // steps(feet down, r_L, r_R): 10 frames with the feet standing (true) or swinging (false).
    const auto steps = [&](std::array<bool, 2> down, const Eigen::Vector3d& r_l, const Eigen::Vector3d& r_r) {
      for (int i = 0; i < 10; ++i) {
        for (std::size_t f = 0; f < 2; ++f)
          root.update_foot(f, down[f] ? Eigen::Vector3d::Zero() : swinging, gravity, level, 0.01);
        root.update_body({r_l, r_r}, 0.01);
      }
    };
    steps({true, true}, {0.25, 0.1, -0.9}, {-0.25, -0.1, -0.9});
    ASSERT_NEAR(root.state().level_z, -0.9, 1e-12);
    steps({true, false}, {0.0, 0.1, -0.9}, {0.0, -0.1, -0.8});
    steps({true, true}, {-0.25, 0.1, -0.9}, {0.25, -0.1, -0.9 + rise});
    const double expected = rise < 0.03 ? -0.9 : -0.9 + rise;  // level_snap_m: 3 cm
    EXPECT_NEAR(root.state().level_z, expected, 1e-9);
    EXPECT_NEAR(root.state().pin_E[1].z(), expected, 1e-9);
    steps({false, true}, {0.0, 0.1, -0.8}, {0.0, -0.1, -0.9});  // over the right foot now
    for (int settle = 0; settle < 10; ++settle) steps({true, true}, {0.25, 0.1, -0.9}, {-0.25, -0.1, -0.9});
    EXPECT_NEAR(root.state().pin_E[0].z(), expected, 1e-9);
    // The root stands `expected + 0.9` high once the handover steps (1 s, handover_s 0.15 s) have decayed.
    EXPECT_NEAR(root.state().p_E.z(), expected + 0.9, 1e-4);
  }
}

}  // namespace
}  // namespace mocap::clients
