// SPDX-License-Identifier: MIT
// SkeletonModel against the simulator's actor: config/full_body.yaml describes BodyMotion's geometry, so
// feeding the simulator's true segment orientations must reproduce its true joint positions.
#include "mocap/server/skeleton_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string_view>
#include <utility>
#include <vector>

#include "body_truth.hpp"
#include "matrix_matchers.hpp"
#include "quat_matchers.hpp"

namespace mocap::server {
namespace {

using test::Quat;

constexpr double kHeading = 30.0 * test::kDegToRad;

struct Instant {
  double t_s;
  std::string_view phase;  ///< BodyMotion::phase(t_s): the instants cover every part of the script
};
constexpr Instant kInstants[] = {{2.0, "calibration pose"},
                                 {10.0, "walking in place"},
                                 {26.0, "arm raises"},
                                 {38.0, "squats"},
                                 {50.0, "turning on the spot"}};

/// Parent → child pairs whose joint BodyMotion puts at the parent's distal end (its bone vector); the
/// shoulders (below the top of the sternum) and hips (beside the pelvis centre) are not among them.
constexpr std::pair<std::string_view, std::string_view> kChainedJoints[] = {
    {"pelvis", "sternum"},        {"sternum", "head"},     {"shoulder_l", "upper_arm_l"},
    {"upper_arm_l", "forearm_l"}, {"forearm_l", "hand_l"}, {"shoulder_r", "upper_arm_r"},
    {"upper_arm_r", "forearm_r"}, {"forearm_r", "hand_r"}, {"thigh_l", "shank_l"},
    {"shank_l", "foot_l"},        {"thigh_r", "shank_r"},  {"shank_r", "foot_r"}};

TEST(SkeletonModel, ForwardKinematicsReproducesTheSimulatorsJoints) {
  const ServerConfig config = test::full_body_config();
  const SkeletonConfig& skeleton = config.actors.front().skeleton;
  const SkeletonModel model(skeleton);
  ASSERT_EQ(model.size(), clients::BodyMotion::segment_count());
  const std::size_t pelvis = test::segment_index(skeleton, "pelvis");
  ASSERT_EQ(model.root(), pelvis);
  const clients::BodyMotion body({.heading_rad = kHeading, .lengths = {}});

  for (const Instant& instant : kInstants) {
    SCOPED_TRACE(testing::Message() << "t = " << instant.t_s << " s");
    ASSERT_EQ(clients::BodyMotion::phase(instant.t_s), instant.phase);
    const test::BodyTruth truth = test::body_truth(body, skeleton, instant.t_s);
    ASSERT_EQ(truth.q_SegToE.size(), model.size());
    std::vector<BonePlacement> bones(model.size());
    EXPECT_EQ(model.forward_kinematics(truth.q_SegToE, bones), 0.0);  // floor: false

    const Eigen::Vector3d fk_pelvis = bones[pelvis].origin;
    const Eigen::Vector3d true_pelvis = truth.p_E[pelvis];
    for (std::size_t i = 0; i < model.size(); ++i) {
      SCOPED_TRACE(skeleton.segments[i].name);
      EXPECT_MATRIX_NEAR(bones[i].origin - fk_pelvis, truth.p_E[i] - true_pelvis, 1e-9);
      const Eigen::Vector3d true_end = truth.p_E[i] + test::turned(truth.q_SegToE[i], truth.bone_Seg[i]);
      EXPECT_MATRIX_NEAR(bones[i].end - fk_pelvis, true_end - true_pelvis, 1e-9);
      // place() walks the ancestors only; it agrees with the full pass.
      const BonePlacement placed = model.place(i, truth.q_SegToE, 0.0);
      EXPECT_MATRIX_NEAR(placed.origin, bones[i].origin, 1e-12);
      EXPECT_MATRIX_NEAR(placed.end, bones[i].end, 1e-12);
    }
    for (const auto& [parent_name, child_name] : kChainedJoints) {
      SCOPED_TRACE(testing::Message() << parent_name << " → " << child_name);
      const std::size_t parent = test::segment_index(skeleton, parent_name);
      const std::size_t child = test::segment_index(skeleton, child_name);
      ASSERT_EQ(model.parent(child), parent);
      EXPECT_MATRIX_NEAR(bones[parent].end - fk_pelvis, truth.p_E[child] - true_pelvis, 1e-9);
      EXPECT_MATRIX_NEAR(bones[parent].end, bones[child].origin, 1e-12);
    }
  }
}

// In the N-pose every segment is the heading rotation, the root sits where the YAML puts it, and the
// simulator's pelvis is there too (it turns about the vertical through it).
TEST(SkeletonModel, NPoseIsTheConfiguredStandingActor) {
  const ServerConfig config = test::full_body_config();
  const SkeletonModel model(config.actors.front().skeleton);
  const clients::BodyMotion body({.heading_rad = kHeading, .lengths = {}});
  const test::BodyTruth truth = test::body_truth(body, config.actors.front().skeleton, 2.0);
  std::vector<BonePlacement> bones(model.size());
  model.forward_kinematics(truth.q_SegToE, bones);
  for (std::size_t i = 0; i < model.size(); ++i) {
    SCOPED_TRACE(config.actors.front().skeleton.segments[i].name);
    EXPECT_QUAT_NEAR(truth.q_SegToE[i], test::rot_z(kHeading), 1e-12);
    EXPECT_MATRIX_NEAR(bones[i].origin, truth.p_E[i], 1e-9);
  }
  EXPECT_MATRIX_NEAR(bones[0].origin, Eigen::Vector3d(0.0, 0.0, 0.96), 1e-15);
}

// joint(i) is the parent → child rotation: q_parent ⊗ joint = q_child; a root's joint is its orientation.
TEST(SkeletonModel, JointRecomposesTheChildOrientation) {
  const ServerConfig config = test::full_body_config();
  const SkeletonModel model(config.actors.front().skeleton);
  const clients::BodyMotion body({.heading_rad = kHeading, .lengths = {}});
  std::vector<std::vector<Quat>> cases;
  for (const Instant& instant : kInstants) {
    cases.push_back(test::body_truth(body, config.actors.front().skeleton, instant.t_s).q_SegToE);
  }
  cases.push_back(test::random_unit_quats(model.size(), 7));
  for (const auto& q : cases) {
    for (std::size_t i = 0; i < model.size(); ++i) {
      SCOPED_TRACE(config.actors.front().skeleton.segments[i].name);
      const Quat joint = model.joint(i, q);
      EXPECT_NEAR(joint.norm(), 1.0, 1e-12);
      if (const auto p = model.parent(i)) {
        EXPECT_QUAT_NEAR(test::hamilton(q[*p], joint), q[i], 1e-12);
      } else {
        EXPECT_QUAT_NEAR(joint, q[i], 0.0);
      }
    }
  }
  // Standing still every joint is the identity and the root's is the heading.
  const auto npose = test::body_truth(body, config.actors.front().skeleton, 2.0).q_SegToE;
  for (std::size_t i = 1; i < model.size(); ++i)
    EXPECT_QUAT_NEAR(model.joint(i, npose), Quat(1, 0, 0, 0), 1e-12);
  EXPECT_QUAT_NEAR(model.joint(0, npose), test::rot_z(kHeading), 1e-12);
}

ServerConfig full_body_with_floor() {
  std::string text = test::full_body_text();
  const std::string off = "floor: false";
  const auto at = text.find(off);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, off.size(), "floor: true");
  ServerConfig config = load_config_text(text, "full_body_floor.yaml");
  EXPECT_TRUE(config.actors.front().skeleton.floor);
  return config;
}

double lowest_z(const std::vector<BonePlacement>& bones) {
  double z = std::numeric_limits<double>::infinity();
  for (const auto& b : bones) z = std::min({z, b.origin.z(), b.end.z()});
  return z;
}

// Standing in the N-pose the feet are lowest: the toes at the ankle height BodyMotion stands on (0.08 m),
// so the floor shift is −0.08 m and brings them to z = 0.
TEST(SkeletonModel, FloorPutsTheLowestPointAtZeroInTheNPose) {
  const ServerConfig config = full_body_with_floor();
  const SkeletonModel model(config.actors.front().skeleton);
  const std::vector<Quat> npose(model.size(), test::rot_z(kHeading));
  std::vector<BonePlacement> bones(model.size());
  const double shift = model.forward_kinematics(npose, bones);
  EXPECT_NEAR(shift, -0.08, 1e-12);
  EXPECT_NEAR(lowest_z(bones), 0.0, 1e-12);
  const std::size_t foot_l = test::segment_index(config.actors.front().skeleton, "foot_l");
  EXPECT_NEAR(bones[foot_l].end.z(), 0.0, 1e-12);
  EXPECT_NEAR(bones[0].origin.z(), 0.96 - 0.08, 1e-12);
}

// With any orientations, floor only shifts along z, and place(i, q, shift) is the frame's bone i.
TEST(SkeletonModel, FloorShiftsAlongZOnlyAndPlaceAgrees) {
  const ServerConfig with_floor = full_body_with_floor();
  const ServerConfig without_floor = test::full_body_config();
  const SkeletonModel floored(with_floor.actors.front().skeleton);
  const SkeletonModel free(without_floor.actors.front().skeleton);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const std::vector<Quat> q = test::random_unit_quats(floored.size(), seed);
    std::vector<BonePlacement> bones(floored.size());
    std::vector<BonePlacement> unshifted(free.size());
    const double shift = floored.forward_kinematics(q, bones);
    EXPECT_EQ(free.forward_kinematics(q, unshifted), 0.0);
    EXPECT_NEAR(shift, -lowest_z(unshifted), 1e-12);
    EXPECT_NEAR(lowest_z(bones), 0.0, 1e-12);
    const Eigen::Vector3d up_shift(0.0, 0.0, shift);
    for (std::size_t i = 0; i < floored.size(); ++i) {
      SCOPED_TRACE(with_floor.actors.front().skeleton.segments[i].name);
      EXPECT_MATRIX_NEAR(bones[i].origin, unshifted[i].origin + up_shift, 1e-12);
      EXPECT_MATRIX_NEAR(bones[i].end, unshifted[i].end + up_shift, 1e-12);
      const BonePlacement placed = floored.place(i, q, shift);
      EXPECT_MATRIX_NEAR(placed.origin, bones[i].origin, 1e-12);
      EXPECT_MATRIX_NEAR(placed.end, bones[i].end, 1e-12);
    }
  }
}

}  // namespace
}  // namespace mocap::server
