// SPDX-License-Identifier: MIT
// Label "dds": the whole chain mocap-sim → mocapd → mocap/segment, as built, on SHM in its own domain.
// Every sample the sim sends must be accepted, and the published orientations (uncalibrated: the
// sensor's orientation) must follow the sim's truth q_SegToE ⊗ q_StoSeg.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <map>

#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "child_process.hpp"
#include "mocap/clients/body_motion.hpp"
#include "mocap/clients/dds_client.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/server/config.hpp"
#include "mocap/wire/wire.hpp"
#include "mocap_test_domains.hpp"
#include "sim_truth.hpp"
#include "status_probe.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
using filters::Quat;

constexpr double kRateHz = 100.0;
constexpr double kDurationS = 12.0;                    // the calibration pose and 7 s of walking in place
constexpr std::int64_t kStartStampNs = 1'000'000'000;  // ImuSimulatorParams::start_stamp_ns

/// Test `index`: 0 in batches, 1 per sample (ctest runs them side by side).
int sim_domain(int index) { return kSimChainDomains.at(index); }

/// Four segments of config/full_body.yaml with reliable keep_all imu and segment topics, so that nothing
/// may be lost, on `domain`.
std::string write_config(const std::filesystem::path& dir) {
  const auto path = dir / "sim_chain.yaml";
  std::ofstream(path)
      << R"(server: { name: mocapd-sim, skeleton_rate_hz: 30, status_period_s: 0.2, stale_after_s: 1.0 }
dds: { domain: 0, transport: shm }
topics:
  imu:      { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  segment:  { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }
  skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
  status:   { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }
earth_frame: enu
filter: { type: robust_two_stage_ekf }
skeleton:
  name: actor
  segments:
    - { name: pelvis,      sensor: imu-01, parent: ~,           length: 0.10 }
    - { name: upper_arm_l, sensor: imu-05, parent: pelvis,      length: 0.30 }
    - { name: forearm_l,   sensor: imu-06, parent: upper_arm_l, length: 0.27 }
    - { name: shank_r,     sensor: imu-16, parent: pelvis,      length: 0.43 }
)";
  return path.string();
}

TEST(SimulatedActor, FullBodyConfigNamesTheActorsSegments) {
  for (const char* name : {"full_body.yaml", "upper_body.yaml"}) {
    const auto config = server::load_config(std::string(MOCAP_CONFIG_DIR) + "/" + name);
    for (const auto& s : config.actors.front().skeleton.segments) {
      EXPECT_TRUE(clients::BodyMotion::segment_index(s.name).has_value()) << name << ": " << s.name;
    }
  }
}

/// mocap-sim (with `sim_options` besides) → mocapd: every sample accepted, the estimates within 5° of the
/// truth.
void expect_chain_follows_truth(int index, const std::vector<std::string>& sim_options) {
  const auto shm_before = fastdds_shm_files();
  const int domain = sim_domain(index);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mocap-sim-chain-" + std::to_string(getpid()) + "-" + std::to_string(index));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string config_path = write_config(dir);
  const auto config = server::load_config(config_path);
  const std::size_t sensors = config.actors.front().skeleton.segments.size();
  const auto ticks = static_cast<std::size_t>(kDurationS * kRateHz);
  std::map<std::string, std::vector<std::pair<std::int64_t, Quat>>> published;
  {
    ChildProcess daemon({MOCAPD_EXE, "--config", config_path, "--domain", std::to_string(domain),
                         "--calibration-file", (dir / "none.calibration.yaml").string()},
                        dir / "mocapd.log");
    dds::Participant participant(domain, config.transport, "sim-chain-test");
    auto* segments =
        participant.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic, config.topics.segment);
    StatusProbe statuses(participant, config);
    ASSERT_TRUE(dds::wait_for_writers(*segments, 1, std::chrono::seconds(15))) << daemon.output();
    ASSERT_TRUE(statuses.await_segment_readers(1, std::chrono::seconds(15))) << daemon.output();

    std::vector<std::string> sim_argv{MOCAP_SIM_EXE,
                                      "--config",
                                      config_path,
                                      "--domain",
                                      std::to_string(domain),
                                      "--speed",
                                      "max",
                                      "--duration",
                                      std::to_string(kDurationS),
                                      "--seed",
                                      "7",
                                      "--heading",
                                      "-120",
                                      "--truth",
                                      (dir / "truth.csv").string()};
    sim_argv.insert(sim_argv.end(), sim_options.begin(), sim_options.end());
    ChildProcess sim(sim_argv, dir / "sim.log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::size_t received = 0;
    const auto every_sample_accepted = [&](const mocap::ServerStatus& s) {
      if (s.sensors().size() != sensors) return false;
      for (const auto& sensor : s.sensors())
        if (sensor.accepted() != ticks) return false;
      return true;
    };
    bool all_accepted = false;
    while (std::chrono::steady_clock::now() < deadline && !(received == sensors * ticks && all_accepted)) {
      mocap::SegmentState state;
      fdds::SampleInfo info;
      while (segments->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        published[state.segment().to_string()].emplace_back(state.stamp_ns(),
                                                            server::from_wire(state.orientation()));
        ++received;
      }
      // accepted only grows: once every sensor has them all, it stays so.
      all_accepted = all_accepted || statuses.await(every_sample_accepted, std::chrono::milliseconds(0));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(sim.wait(std::chrono::seconds(10)), 0) << sim.output();
    EXPECT_EQ(received, sensors * ticks) << daemon.output();
    const auto& status = statuses.last();
    ASSERT_TRUE(status.has_value());
    for (const auto& sensor : status->sensors()) {
      EXPECT_EQ(sensor.accepted(), ticks) << sensor.sensor_id();
      EXPECT_EQ(sensor.rejected_non_finite() + sensor.rejected_out_of_range() +
                    sensor.rejected_stamp_order() + sensor.sequence_gaps(),
                0u)
          << sensor.sensor_id();
    }
    daemon.signal(SIGTERM);
    EXPECT_EQ(daemon.wait(std::chrono::seconds(15)), 0) << daemon.output();
  }

  const auto truth = read_truth(dir / "truth.csv");
  const auto mountings = read_mountings(dir / "truth.mounting.csv");
  const double converged_after_s = 3.0;
  for (const auto& [segment, states] : published) {
    SCOPED_TRACE(segment);
    ASSERT_EQ(truth.at(segment).size(), ticks);
    double worst = 0.0;
    double sum_sq = 0.0;
    std::size_t n = 0;
    for (const auto& [stamp_ns, q] : states) {
      // Stamps are the nominal tick plus less than a third of a period of jitter.
      const double t = static_cast<double>(stamp_ns - kStartStampNs) * 1e-9;
      if (t < converged_after_s) continue;
      const auto tick = static_cast<std::size_t>(std::floor(t * kRateHz + 0.5));
      const Quat q_StoE = filters::quat_mul(truth.at(segment).at(tick).q_SegToE, mountings.at(segment));
      const double e = filters::angle_between(q, q_StoE) * 180.0 / std::numbers::pi;
      worst = std::max(worst, e);
      sum_sq += e * e;
      ++n;
    }
    std::printf("%-12s %zu estimates after %.0f s: RMS %.2f deg, worst %.2f deg\n", segment.c_str(), n,
                converged_after_s, std::sqrt(sum_sq / static_cast<double>(n)), worst);
    EXPECT_LT(worst, 5.0);
  }
  EXPECT_EQ(published.size(), sensors);
  expect_no_shm_leftovers(shm_before, domain);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

// mocap-sim's default: one ImuBatch per tick on mocap/imu_batch, as a suit's hub sends.
TEST(SimulatedActor, ChainSimInBatchesToDaemonFollowsTheTruth) { expect_chain_follows_truth(0, {}); }

// One ImuSample per message on mocap/imu: the same samples, the same result.
TEST(SimulatedActor, ChainSimPerSampleToDaemonFollowsTheTruth) {
  expect_chain_follows_truth(1, {"--per-sample"});
}

}  // namespace
}  // namespace mocap::test
