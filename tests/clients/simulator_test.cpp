// SPDX-License-Identifier: MIT
// The scripted actor and its IMUs against their own truth: every reading must be what the forward
// kinematics imply, checked by independent means (integration, finite differences, closed forms).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mocap/clients/body_motion.hpp"
#include "mocap/clients/imu_simulator.hpp"
#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"

namespace mocap::clients {
namespace {

using filters::Quat;
using filters::quat_mul;
constexpr double kDeg = std::numbers::pi / 180.0;

/// One sensor on every segment, ids s00..s16.
std::vector<std::pair<std::string, std::size_t>> all_segments() {
  std::vector<std::pair<std::string, std::size_t>> out;
  for (std::size_t i = 0; i < BodyMotion::segment_count(); ++i) out.emplace_back("s" + std::to_string(i), i);
  return out;
}

ImuSimulatorParams exact(std::uint64_t seed = 1) {
  ImuSimulatorParams p;
  p.seed = seed;
  p.noise = ImuNoise::none();
  return p;
}

Quat q_StoE(const SimulatedTick& tick, const SimulatedSensor& s) {
  return quat_mul(tick.truth[s.segment].pose.q_SegToE, s.q_StoSeg);
}

Eigen::Vector3d up_force(double g) { return g * Eigen::Vector3d::UnitZ(); }

/// The mean of f(τ) over the interval [t − dt, t] a reading averages, by the midpoint rule on 16 parts: a
/// quadrature of its own, not the simulator's.
template <typename F>
Eigen::Vector3d interval_mean(double t, double dt, F f) {
  constexpr int kParts = 16;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < kParts; ++k) sum += f(t - dt + (k + 0.5) * dt / kParts);
  return sum / kParts;
}

/// Sensor s's frame at τ, from the segment poses alone.
Eigen::Matrix3d c_EtoS(const BodyMotion& body, const SimulatedSensor& s, double tau) {
  const auto pose = body.poses(tau)[s.segment];
  return filters::rotation_matrix(quat_mul(pose.q_SegToE, s.q_StoSeg)).transpose();
}

TEST(BodyMotion, NPoseIsTheHeadingForEverySegmentAndTheLoopCloses) {
  for (const double heading_deg : {0.0, 90.0, -135.0, 200.0}) {
    SCOPED_TRACE(heading_deg);
    const BodyMotion body({.heading_rad = heading_deg * kDeg, .lengths = {}});
    const Quat expected = filters::quat_from_rotation_vector(Eigen::Vector3d::UnitZ() * heading_deg * kDeg);
    for (const auto& pose : body.poses(2.0))
      EXPECT_LT(filters::angle_between(pose.q_SegToE, expected), 1e-12);
    const auto start = body.poses(0.0);
    const auto looped = body.poses(BodyMotion::kLoopSeconds);
    for (std::size_t i = 0; i < start.size(); ++i) {
      EXPECT_LT(filters::angle_between(start[i].q_SegToE, looped[i].q_SegToE), 1e-9);
      EXPECT_LT((start[i].p_E - looped[i].p_E).norm(), 1e-9);
    }
  }
}

TEST(BodyMotion, LengthsComeFromTheMapWhereNamed) {
  const BodyMotion body({.heading_rad = 0.0, .lengths = {{"thigh_l", 0.5}, {"not_a_segment", 3.0}}});
  const auto thigh = *BodyMotion::segment_index("thigh_l");
  EXPECT_DOUBLE_EQ(body.bone_Seg(thigh).norm(), 0.5);
  EXPECT_DOUBLE_EQ(body.bone_Seg(*BodyMotion::segment_index("thigh_r")).norm(), 0.45);  // default
  // The knee is at the thigh's distal end.
  const auto poses = body.poses(1.0);
  const auto shank = *BodyMotion::segment_index("shank_l");
  EXPECT_NEAR((poses[shank].p_E - poses[thigh].p_E).norm(), 0.5, 1e-12);
  EXPECT_EQ(BodyMotion::parent(shank), thigh);
  EXPECT_FALSE(BodyMotion::parent(0).has_value());
}

TEST(BodyMotion, PhasesFollowTheScript) {
  EXPECT_EQ(BodyMotion::phase(1.0), "calibration pose");
  EXPECT_EQ(BodyMotion::phase(10.0), "walking in place");
  EXPECT_EQ(BodyMotion::phase(25.0), "arm raises");
  EXPECT_EQ(BodyMotion::phase(38.0), "squats");
  EXPECT_EQ(BodyMotion::phase(50.0), "turning on the spot");
  EXPECT_EQ(BodyMotion::phase(61.0), "calibration pose");
}

// Integrating the noise-free gyro over the whole loop from the true start reproduces the true sensor
// orientation: the body rates are the derivative of the orientations the truth reports.
TEST(ImuSimulator, GyroIntegratesToTheTruthOrientation) {
  const BodyMotion body({.heading_rad = 30.0 * kDeg, .lengths = {}});
  ImuSimulator sim(body, all_segments(), exact());
  const auto first = sim.next();
  std::vector<Quat> q;
  for (const auto& s : sim.sensors()) q.push_back(q_StoE(first, s));
  const double dt = 1.0 / sim.params().rate_hz;
  double worst = 0.0;
  double peak_rate = 0.0;
  const auto ticks = static_cast<int>(BodyMotion::kLoopSeconds * sim.params().rate_hz);
  for (int k = 1; k <= ticks; ++k) {
    const auto tick = sim.next();
    for (std::size_t i = 0; i < q.size(); ++i) {
      // Each reading is the mean rate over the interval before it: its turn, applied in the sensor frame.
      q[i] = quat_mul(q[i], filters::quat_from_rotation_vector(tick.samples[i].gyr_S * dt)).normalized();
      worst = std::max(worst, filters::angle_between(q[i], q_StoE(tick, sim.sensors()[i])));
      peak_rate = std::max(peak_rate, tick.samples[i].gyr_S.norm());
    }
  }
  RecordProperty("worst_drift_deg", std::to_string(worst / kDeg));
  std::printf("gyro integration over %d s, 17 sensors: worst error %.4f deg (peak rate %.2f rad/s)\n",
              static_cast<int>(BodyMotion::kLoopSeconds), worst / kDeg, peak_rate);
  EXPECT_GT(peak_rate, 2.0);  // the script does move
  EXPECT_LT(worst, 1e-4 * kDeg);
}

TEST(ImuSimulator, AccelerometerAtRestInTheNPoseIsGravityAlongUp) {
  const BodyMotion body({.heading_rad = -60.0 * kDeg, .lengths = {}});
  ImuSimulator sim(body, all_segments(), exact());
  for (double t = 0.0; t < BodyMotion::kCalibrationSeconds - 0.5; t += 0.01) {
    const auto tick = sim.next();
    for (std::size_t i = 0; i < sim.sensors().size(); ++i) {
      const Eigen::Matrix3d c = filters::rotation_matrix(q_StoE(tick, sim.sensors()[i]));
      EXPECT_LT((tick.samples[i].acc_S - c.transpose() * up_force(filters::kStandardGravity)).norm(), 1e-6);
      EXPECT_LT(tick.samples[i].gyr_S.norm(), 1e-9);
    }
  }
}

// During walking and squats the accelerometer is not gravity alone, and what it adds is the second
// derivative of the mount point's position, here taken from poses() by finite differences, independently
// of the simulator's rigid-body formula, and averaged over the reading's interval.
TEST(ImuSimulator, AccelerometerCarriesTheLinearAccelerationOfTheMountPoint) {
  const BodyMotion body({.heading_rad = 10.0 * kDeg, .lengths = {}});
  ImuSimulator sim(body, all_segments(), exact());
  const double dt = 1.0 / sim.params().rate_hz;
  const double h = 5e-3;
  double worst_mismatch = 0.0;
  double largest_linear = 0.0;
  const auto mount_E = [&](double t, const SimulatedSensor& s) {
    const auto p = body.poses(t)[s.segment];
    return Eigen::Vector3d(p.p_E + filters::rotate(p.q_SegToE, s.r_Seg));
  };
  for (int k = 0; k < 4400; ++k) {
    const auto tick = sim.next();
    const bool moving = (tick.t_s > 6.0 && tick.t_s < 19.0) || (tick.t_s > 33.0 && tick.t_s < 43.0);
    if (!moving || k % 7 != 0) continue;
    for (std::size_t i = 0; i < sim.sensors().size(); ++i) {
      const auto& s = sim.sensors()[i];
      const Eigen::Vector3d expected = interval_mean(tick.t_s, dt, [&](double tau) {
        const Eigen::Vector3d a_E =
            (mount_E(tau + h, s) - 2.0 * mount_E(tau, s) + mount_E(tau - h, s)) / (h * h);
        return Eigen::Vector3d(c_EtoS(body, s, tau) * (a_E + up_force(filters::kStandardGravity)));
      });
      worst_mismatch = std::max(worst_mismatch, (tick.samples[i].acc_S - expected).norm());
      const Eigen::Matrix3d c = filters::rotation_matrix(q_StoE(tick, s)).transpose();
      largest_linear =
          std::max(largest_linear, (tick.samples[i].acc_S - c * up_force(filters::kStandardGravity)).norm());
    }
  }
  std::printf("accelerometer while moving: linear part up to %.2f m/s^2, vs finite differences %.2e m/s^2\n",
              largest_linear, worst_mismatch);
  EXPECT_GT(largest_linear, 2.0);
  EXPECT_LT(worst_mismatch, 0.02);
}

TEST(ImuSimulator, MagnetometerIsTheFieldWithItsDip) {
  const BodyMotion body;
  ImuSimulator exact_sim(body, all_segments(), exact());
  ImuSimulatorParams noisy_params;
  ImuSimulator noisy_sim(body, all_segments(), noisy_params);
  const double dt = 1.0 / exact_sim.params().rate_hz;
  const Eigen::Vector3d field_E(0.0, 49.0 * std::cos(67.0 * kDeg), -49.0 * std::sin(67.0 * kDeg));
  double worst_noisy = 0.0;
  double worst_moving = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const auto tick = exact_sim.next();
    const auto noisy = noisy_sim.next();
    const bool standing = tick.t_s < BodyMotion::kCalibrationSeconds - 0.5;
    for (std::size_t i = 0; i < exact_sim.sensors().size(); ++i) {
      const auto& s = exact_sim.sensors()[i];
      const Quat q = q_StoE(tick, s);
      const Eigen::Vector3d m_E = filters::rotate(q, tick.samples[i].mag_S);
      if (standing) {
        EXPECT_NEAR(m_E.norm(), 49.0, 1e-9);
        EXPECT_NEAR(std::asin(-m_E.z() / m_E.norm()), 67.0 * kDeg, 1e-9);  // dip below the horizon
        EXPECT_NEAR(m_E.x(), 0.0, 1e-9);                                   // along north
        EXPECT_GT(m_E.y(), 0.0);
      } else if (k % 10 == 0) {
        const Eigen::Vector3d expected = interval_mean(
            tick.t_s, dt, [&](double tau) { return Eigen::Vector3d(c_EtoS(body, s, tau) * field_E); });
        worst_moving = std::max(worst_moving, (tick.samples[i].mag_S - expected).norm());
      }
      const Eigen::Vector3d n_E = filters::rotate(q, noisy.samples[i].mag_S);
      worst_noisy =
          std::max(worst_noisy, std::acos(std::clamp(n_E.normalized().dot(m_E.normalized()), -1.0, 1.0)));
    }
  }
  EXPECT_LT(worst_moving, 1e-3);  // µT: the field's mean over each interval
  EXPECT_LT(worst_noisy, 5.0 * kDeg);
}

TEST(ImuSimulator, MagneticDisturbanceOnlyNearItsSegment) {
  const BodyMotion body;
  auto params = exact();
  params.mag_disturbance_segment = "forearm_r";
  ImuSimulator sim(body, all_segments(), params);
  const double dt = 1.0 / sim.params().rate_hz;
  const auto disturbed = *BodyMotion::segment_index("forearm_r");
  for (int k = 0; k <= 2600; ++k) {
    const auto tick = sim.next();
    if (k != 100 && k != 2600) continue;
    for (std::size_t i = 0; i < sim.sensors().size(); ++i) {
      const auto& s = sim.sensors()[i];
      const Eigen::Vector3d undisturbed_S = interval_mean(tick.t_s, dt, [&](double tau) {
        return Eigen::Vector3d(c_EtoS(body, s, tau) * sim.mag_field_E());
      });
      const double off = (tick.samples[i].mag_S - undisturbed_S).norm();
      if (i == disturbed && k == 2600) {
        EXPECT_NEAR(off, params.mag_disturbance_strength, 1e-3);  // at the pulse's peak, t = 26 s
      } else {
        EXPECT_LT(off, 1e-3) << "sensor " << i << " tick " << k;
      }
    }
  }
  params.mag_disturbance_segment = "spine";
  EXPECT_THROW(ImuSimulator(body, all_segments(), params), std::invalid_argument);
}

TEST(ImuSimulator, SameSeedSameSamplesOtherSeedOtherMountings) {
  const BodyMotion body;
  ImuSimulator a(body, all_segments(), {});
  ImuSimulator b(body, all_segments(), {});
  ImuSimulatorParams other_seed;
  other_seed.seed = 2;
  ImuSimulator c(body, all_segments(), other_seed);
  ImuSimulator a_exact(body, all_segments(), exact());
  for (std::size_t i = 0; i < a.sensors().size(); ++i) {
    EXPECT_EQ(a.sensors()[i].q_StoSeg, b.sensors()[i].q_StoSeg);
    EXPECT_EQ(a.sensors()[i].q_StoSeg, a_exact.sensors()[i].q_StoSeg);  // noise does not move mountings
    EXPECT_GT(filters::angle_between(a.sensors()[i].q_StoSeg, c.sensors()[i].q_StoSeg), 1.0 * kDeg);
  }
  bool any_difference = false;
  for (int k = 0; k < 700; ++k) {
    const auto ta = a.next();
    const auto tb = b.next();
    const auto tc = c.next();
    for (std::size_t i = 0; i < ta.samples.size(); ++i) {
      ASSERT_EQ(ta.samples[i].stamp_ns, tb.samples[i].stamp_ns);
      ASSERT_EQ(ta.samples[i].gyr_S, tb.samples[i].gyr_S);
      ASSERT_EQ(ta.samples[i].acc_S, tb.samples[i].acc_S);
      ASSERT_EQ(ta.samples[i].mag_S, tb.samples[i].mag_S);
      any_difference = any_difference || ta.samples[i].acc_S != tc.samples[i].acc_S;
    }
  }
  EXPECT_TRUE(any_difference);
}

TEST(ImuSimulator, StampsJitterButStayInOrder) {
  const BodyMotion body;
  ImuSimulator sim(body, {{"imu", 0}}, {});
  std::int64_t last = 0;
  bool jittered = false;
  for (int k = 0; k < 2000; ++k) {
    const auto tick = sim.next();
    const std::int64_t nominal = sim.params().start_stamp_ns + k * 10'000'000LL;
    const std::int64_t stamp = tick.samples[0].stamp_ns;
    EXPECT_GE(stamp, nominal);
    EXPECT_LE(stamp, nominal + 3'400'000);
    EXPECT_GT(stamp, last);
    jittered = jittered || stamp != nominal;
    last = stamp;
  }
  EXPECT_TRUE(jittered);
}

// The bias is what the gyro reads at rest on average; it differs between sensors and stays bounded.
TEST(ImuSimulator, GyroBiasIsConstantPlusBoundedWander) {
  const BodyMotion body;
  ImuSimulator sim(body, all_segments(), {});
  std::vector<Eigen::Vector3d> mean(sim.sensors().size(), Eigen::Vector3d::Zero());
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const auto tick = sim.next();
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += tick.samples[i].gyr_S / n;
  }
  double largest = 0.0;
  for (const auto& m : mean) largest = std::max(largest, m.norm());
  EXPECT_GT(largest, 0.005);  // biases are there
  EXPECT_LT(largest, 0.1);    // but of MEMS size (σ 0.01 rad/s constant, 0.002 wandering)
  EXPECT_NE(mean[0], mean[1]);
}

}  // namespace
}  // namespace mocap::clients
