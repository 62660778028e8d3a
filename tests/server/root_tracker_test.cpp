// SPDX-License-Identifier: MIT
// The actor's motion through the room in the FilterBank, without DDS: a configuration of two foot sensors
// and no body (foot-only mode, each foot a root of its own) on mocap-sim's straight 20 m walk. Each foot's
// segment must walk the 20 m its truth walked; a configuration without feet keeps its root where its offset
// is.
#include <gtest/gtest.h>

#include "mocap/clients/body_motion.hpp"
#include "mocap/clients/imu_simulator.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/filter_bank.hpp"

namespace mocap::server {
namespace {

/// config/feet_only.yaml's feet, on sensors l and r.
constexpr const char* kFeetOnly = R"(skeleton:
  foot_left: foot_l
  foot_right: foot_r
  segments:
    - { name: foot_l, sensor: l, length: 0.20, direction: forward, offset: [0, 0.09, 0.08],
        filter: &foot { accel_filter_tau: 0, accel_gate: 0.5, accel_gate_rate: 0.5, rest_time: 0.1, rest_filter_tau: 0.05 } }
    - { name: foot_r, sensor: r, length: 0.20, direction: forward, offset: [0, -0.09, 0.08], filter: *foot }
)";

/// Runs the walk through a bank of `config_text`; returns each segment's displacement (origin, F = earth)
/// from the first frame after the warm-up to the end, and the truth's of the same segment; each frame's
/// root with the truth's contacts; and, if `reset_at_s`, the segments' origins in the first frame after a
/// reset_position() at that time (with `by_calibration`, the calibration is put in force only then).
struct Walked {
  std::vector<Eigen::Vector3d> estimated, truth;
  std::vector<std::pair<RootEstimate, std::array<bool, 2>>> roots;  ///< per frame after the warm-up
  std::vector<Eigen::Vector3d> after_reset;
};
Walked walk(const std::string& config_text, std::optional<double> reset_at_s = std::nullopt,
            bool by_calibration = false) {
  const ServerConfig config = load_config_text(config_text, "walk.yaml");
  FilterBank bank(config);
  const auto& segments = config.actors.front().skeleton.segments;
  const clients::BodyMotion body(
      {.heading_rad = 0.6, .lengths = {}, .warmup_s = 8.0, .move = clients::Move::kStraight});
  std::vector<std::pair<std::string, std::size_t>> sensors;
  for (const auto& s : segments) sensors.emplace_back(s.sensor, *clients::BodyMotion::segment_index(s.name));
  clients::ImuSimulatorParams params;
  params.seed = 31;
  clients::ImuSimulator sim(body, sensors, params);
  Calibration calibration{"npose", 0.0, {}};
  for (const auto& s : sim.sensors()) calibration.mountings[s.sensor_id] = s.q_StoSeg;
  if (!by_calibration) bank.set_calibration(calibration);
  Walked out;
  std::vector<Eigen::Vector3d> first_estimate, first_truth;
  std::int64_t now_ns = 0;
  std::uint32_t seq = 0;
  for (clients::SimulatedTick tick = sim.next(); tick.t_s < body.locomotion()->end_s() + 1.0;
       tick = sim.next()) {
    now_ns = static_cast<std::int64_t>(tick.t_s * 1e9);
    for (std::size_t i = 0; i < sensors.size(); ++i)
      bank.push(sensors[i].first, seq, tick.samples[i], now_ns);
    ++seq;
    if (tick.index % 2 != 0) continue;  // frames at 50 Hz
    if (reset_at_s && tick.t_s >= *reset_at_s && out.after_reset.empty()) {
      if (by_calibration) {
        bank.set_calibration(calibration);
      } else {
        bank.reset_position();
      }
    }
    const auto frame = bank.frame(now_ns);
    if (reset_at_s && tick.t_s >= *reset_at_s && out.after_reset.empty()) {
      for (const auto& e : frame) out.after_reset.push_back(e.bone.origin);
    }
    if (tick.t_s < 9.0) continue;  // the filters settle while the actor stands
    out.roots.emplace_back(bank.frame_root(), body.contacts(tick.t_s).value());
    out.estimated.clear();
    out.truth.clear();
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      out.estimated.push_back(frame[i].bone.origin);
      out.truth.push_back(tick.truth[sensors[i].second].pose.p_E);
    }
    if (first_estimate.empty()) {
      first_estimate = out.estimated;
      first_truth = out.truth;
    }
  }
  for (std::size_t i = 0; i < out.estimated.size(); ++i) {
    out.estimated[i] -= first_estimate[i];
    out.truth[i] -= first_truth[i];
  }
  return out;
}

TEST(RootTracker, FeetOnlyEachFootWalksItsTwentyMetres) {
  const auto config = load_config_text(kFeetOnly, "feet.yaml");
  const auto tracker =
      RootTracker::make(config.actors.front().skeleton, SkeletonModel(config.actors.front().skeleton));
  ASSERT_TRUE(tracker.has_value());
  EXPECT_EQ(tracker->mode(), RootMode::kFeetOnly);
  const Walked w = walk(kFeetOnly);
  for (std::size_t foot = 0; foot < 2; ++foot) {
    SCOPED_TRACE(foot);
    const double walked = w.truth[foot].head<2>().norm();
    ASSERT_GT(walked, 19.0);
    EXPECT_NEAR(w.estimated[foot].head<2>().norm(), walked, 0.02 * walked);
    EXPECT_LT((w.estimated[foot] - w.truth[foot]).head<2>().norm(), 0.03 * walked);
    EXPECT_LT(std::abs(w.estimated[foot].z() - w.truth[foot].z()), 0.05);
  }
}

TEST(RootTracker, FeetOnlyRootIsTheFeetsMidpointWithTheirContacts) {
  const Walked w = walk(kFeetOnly);
  ASSERT_FALSE(w.roots.empty());
  std::size_t contacts_right = 0;
  Eigen::Vector2d integrated = Eigen::Vector2d::Zero();  // of the velocity, frames 20 ms apart
  for (const auto& [root, truth] : w.roots) {
    ASSERT_TRUE(root.source.has_value());
    EXPECT_NE(*root.source, filters::RootSource::kFrozen);
    for (std::size_t f = 0; f < 2; ++f) contacts_right += root.contact[f] == truth[f] ? 1 : 0;
    integrated += 0.02 * root.velocity_F.head<2>();
  }
  // The detector ends a stance some tens of milliseconds after the heel rose and starts one as late.
  EXPECT_GT(static_cast<double>(contacts_right) / static_cast<double>(2 * w.roots.size()), 0.9);
  // The root is the feet's midpoint, and its velocity is the rate of its position.
  const Eigen::Vector3d midpoint = 0.5 * (w.estimated[0] + w.estimated[1]);
  const Eigen::Vector2d travelled =
      w.roots.back().first.position_F.head<2>() - w.roots.front().first.position_F.head<2>();
  EXPECT_LT((travelled - midpoint.head<2>()).norm(), 0.01);
  ASSERT_GT(travelled.norm(), 19.0);
  EXPECT_LT((integrated - travelled).norm(), 0.02 * travelled.norm())
      << "the velocity integrates to " << integrated.transpose() << " m, the root went "
      << travelled.transpose();
}

TEST(RootTracker, ResetPositionPutsTheFeetBackWhereTheConfigurationHasThem) {
  const auto config = load_config_text(kFeetOnly, "feet.yaml");
  const Walked w = walk(kFeetOnly, 20.0);  // halfway along the walk
  ASSERT_EQ(w.after_reset.size(), 2u);
  ASSERT_GT(w.truth[0].head<2>().norm(), 19.0);
  for (std::size_t foot = 0; foot < 2; ++foot) {
    const Eigen::Vector3d& offset = config.actors.front().skeleton.segments[foot].offset;
    EXPECT_LT((w.after_reset[foot] - offset).head<2>().norm(), 1e-9) << foot;
  }
  // And it walks on from there: the rest of the walk, not all of it.
  EXPECT_LT(w.estimated[0].head<2>().norm(), 0.8 * w.truth[0].head<2>().norm());
}

// Before a calibration the feet were placed with orientations that were not the segments': the new
// mountings start the root again where the configuration has it.
TEST(RootTracker, ANewCalibrationPutsTheFeetBackWhereTheConfigurationHasThem) {
  const auto config = load_config_text(kFeetOnly, "feet.yaml");
  const Walked w = walk(kFeetOnly, 20.0, /*by_calibration=*/true);
  ASSERT_EQ(w.after_reset.size(), 2u);
  for (std::size_t foot = 0; foot < 2; ++foot) {
    const Eigen::Vector3d& offset = config.actors.front().skeleton.segments[foot].offset;
    EXPECT_LT((w.after_reset[foot] - offset).norm(), 1e-9) << foot;
  }
}

TEST(RootTracker, WithoutFeetTheRootStaysAtItsOffset) {
  std::string pinned = kFeetOnly;
  pinned.erase(pinned.find("  foot_left"), pinned.find("  segments") - pinned.find("  foot_left"));
  const auto config = load_config_text(pinned, "pinned.yaml");
  EXPECT_FALSE(
      RootTracker::make(config.actors.front().skeleton, SkeletonModel(config.actors.front().skeleton)));
  const Walked w = walk(pinned);
  for (std::size_t foot = 0; foot < 2; ++foot) EXPECT_LT(w.estimated[foot].norm(), 1e-9);
  ASSERT_FALSE(w.roots.empty());
  const RootEstimate& root = w.roots.back().first;
  EXPECT_FALSE(root.source.has_value());
  EXPECT_EQ(root.position_F, config.actors.front().skeleton.segments.front().offset);
  EXPECT_EQ(root.velocity_F, Eigen::Vector3d::Zero());
  EXPECT_EQ(root.contact, (std::array<bool, 2>{false, false}));
}

}  // namespace
}  // namespace mocap::server
