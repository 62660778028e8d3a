// SPDX-License-Identifier: MIT
// Label "dds": the skeleton's proof (docs/skeleton.md, "Proof and figures"), between real processes on SHM.
// mocap-sim plays the 17-sensor actor with random mountings facing a random heading; mocap-command calibrates
// mocapd; the test reads the time-aligned SkeletonFrames and compares them with the sim's truth: segment
// orientations in the skeleton frame, joint rotations and forward-kinematics positions over the whole
// scripted minute. Then mocapd restarts from its calibration file with the actor facing elsewhere, and a
// heading reset must turn every segment about the vertical only.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "child_process.hpp"
#include "config_rewrite.hpp"
#include "mocap/clients/body_motion.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/filters/euler.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/server/config.hpp"
#include "mocap_test_domains.hpp"
#include "sim_truth.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using filters::Quat;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRateHz = 100.0;                      // mocap-sim's default sample rate
constexpr std::int64_t kStartStampNs = 1'000'000'000;  // ImuSimulatorParams::start_stamp_ns
constexpr double kHeading1Deg = 143.0;                 // the actor faces north-west while calibrating
constexpr double kHeading2Deg = -61.0;                 // and south-east after the restart
const std::string kFullBody = std::string(MOCAP_CONFIG_DIR) + "/full_body.yaml";
// The filters' headings settle over about 15 s at rest (docs/skeleton.md): calibrate after a warm-up.
constexpr double kWarmup1S = 20.0;
constexpr double kCalibrateAtS = 14.0;
constexpr double kWarmup2S = 20.0;
constexpr double kResetAtS = 15.0;
constexpr double kScriptS = clients::BodyMotion::kLoopSeconds;
constexpr double kStillS = clients::BodyMotion::kCalibrationSeconds;
constexpr double kPace = 2.0;  // mocap-sim --speed

int proof_domain() { return kSkeletonProofDomains.at(0); }

/// config/full_body.yaml with reliable keep_all mocap/imu and mocap/segment: on a loaded machine (the
/// test command runs two tests at once on two cores) nothing may be lost, so every run judges the
/// filters on the same samples.
std::string lossless_config(const std::filesystem::path& dir) {
  return rewrite_config(kFullBody, dir / "full_body_lossless.yaml", [](std::string& line) {
    if (line.starts_with("  imu:") || line.starts_with("  segment:")) make_lossless(line);
  });
}

Quat yaw(double rad) { return filters::quat_from_rotation_vector(Eigen::Vector3d(0.0, 0.0, rad)); }
Quat quat_of(const mocap::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Vector3d vec_of(const mocap::Vector3& v) { return {v.x(), v.y(), v.z()}; }

struct Frame {
  Clock::time_point received;
  mocap::SkeletonFrame frame;
};

/// The sim time (s) of the first frame in which every segment is calibrated; infinity if none is.
double first_calibrated_s(const std::vector<Frame>& frames) {
  for (const auto& f : frames) {
    const auto& segments = f.frame.segments();
    if (!segments.empty() &&
        std::all_of(segments.begin(), segments.end(), [](const auto& s) { return s.calibrated(); }))
      return static_cast<double>(f.frame.stamp_ns() - kStartStampNs) * 1e-9;
  }
  return std::numeric_limits<double>::infinity();
}

/// mocapd on the proof's domain with its calibration file in `dir`.
/// Where the test's processes meet: scratch directory, DDS domain, configuration (lossless_config).
struct Rig {
  std::filesystem::path dir;
  int domain;
  std::string config;
};

ChildProcess start_daemon(const Rig& rig, const std::string& log) {
  const auto& [dir, domain, config] = rig;
  return ChildProcess({MOCAPD_EXE, "--config", config, "--domain", std::to_string(domain),
                       "--calibration-file", (dir / "calibration.yaml").string()},
                      dir / log);
}

/// The actor warms up standing still for `warmup_s`, then plays the script until `duration_s`, at kPace.
ChildProcess start_sim(const Rig& rig, double warmup_s, double duration_s, double heading_deg,
                       const std::string& name) {
  const auto& [dir, domain, config] = rig;
  return ChildProcess(
      {MOCAP_SIM_EXE, "--config", config, "--domain", std::to_string(domain), "--speed",
       std::to_string(kPace), "--warmup", std::to_string(warmup_s), "--duration", std::to_string(duration_s),
       "--seed", "11", "--heading", std::to_string(heading_deg), "--truth", (dir / (name + ".csv")).string()},
      dir / (name + ".log"));
}

ChildProcess run_command(const Rig& rig, const std::vector<std::string>& args, const std::string& log) {
  const auto& [dir, domain, config] = rig;
  std::vector<std::string> argv{MOCAP_COMMAND_EXE, "--config", config, "--domain", std::to_string(domain)};
  argv.insert(argv.end(), args.begin(), args.end());
  return ChildProcess(argv, dir / log);
}

/// Errors of one run against the truth, per segment.
struct Errors {
  double orientation_sq = 0.0;  ///< deg²
  double joint_sq = 0.0;        ///< deg²
  double position_sq = 0.0;     ///< m², origin relative to the pelvis origin
  double position_max = 0.0;    ///< m
  std::size_t n = 0;
  [[nodiscard]] double orientation_rms() const { return std::sqrt(orientation_sq / static_cast<double>(n)); }
  [[nodiscard]] double joint_rms() const { return std::sqrt(joint_sq / static_cast<double>(n)); }
  [[nodiscard]] double position_rms() const { return std::sqrt(position_sq / static_cast<double>(n)); }
};

/// The truth tick of a frame's instant: stamps are the nominal tick plus under a third of a period.
std::size_t tick_of(std::int64_t stamp_ns) {
  return static_cast<std::size_t>(
      std::floor(static_cast<double>(stamp_ns - kStartStampNs) * 1e-9 * kRateHz + 0.5));
}

/// Compares every frame whose instant is in [from_s, to_s) with the truth seen from the skeleton frame
/// F = earth turned by `heading_deg`; returns the errors by segment, and writes each to `csv` (kept in
/// the scratch directory when the test fails).
std::map<std::string, Errors> compare(const std::vector<Frame>& frames,
                                      const std::map<std::string, std::vector<TruthPose>>& truth,
                                      double heading_deg, double from_s, double to_s,
                                      const std::filesystem::path& csv) {
  const Quat q_EtoF = yaw(-heading_deg * kDeg);
  std::map<std::string, Errors> out;
  std::ofstream log(csv);
  log << "t,segment,orientation_deg,joint_deg,position_m\n";
  for (const auto& f : frames) {
    const double t = static_cast<double>(f.frame.stamp_ns() - kStartStampNs) * 1e-9;
    if (t < from_s || t >= to_s) continue;
    const std::size_t tick = tick_of(f.frame.stamp_ns());
    std::map<std::string, const mocap::SegmentState*> by_name;
    for (const auto& s : f.frame.segments()) by_name[s.segment().to_string()] = &s;
    const auto& pelvis_truth = truth.at("pelvis").at(tick);
    const Eigen::Vector3d pelvis = vec_of(by_name.at("pelvis")->position());
    for (const auto& s : f.frame.segments()) {
      const auto& t_seg = truth.at(s.segment().to_string()).at(tick);
      Errors& e = out[s.segment().to_string()];
      const double orientation =
          filters::angle_between(quat_of(s.orientation()), filters::quat_mul(q_EtoF, t_seg.q_SegToE)) / kDeg;
      const auto parent =
          clients::BodyMotion::parent(*clients::BodyMotion::segment_index(s.segment().to_string()));
      const Quat joint_truth =
          parent ? filters::quat_mul(
                       filters::quat_conj(
                           truth.at(std::string(clients::kBodySegmentNames[*parent])).at(tick).q_SegToE),
                       t_seg.q_SegToE)
                 : filters::quat_mul(q_EtoF, t_seg.q_SegToE);
      const double joint = filters::angle_between(quat_of(s.joint()), joint_truth) / kDeg;
      const Eigen::Vector3d relative_truth =
          filters::rotate(q_EtoF, Eigen::Vector3d(t_seg.p_E - pelvis_truth.p_E));
      const double position = (vec_of(s.position()) - pelvis - relative_truth).norm();
      log << t << ',' << s.segment() << ',' << orientation << ',' << joint << ',' << position << '\n';
      e.orientation_sq += orientation * orientation;
      e.joint_sq += joint * joint;
      e.position_sq += position * position;
      e.position_max = std::max(e.position_max, position);
      ++e.n;
    }
  }
  return out;
}

Errors total(const std::map<std::string, Errors>& by_segment) {
  Errors all;
  for (const auto& [name, e] : by_segment) {
    all.orientation_sq += e.orientation_sq;
    all.joint_sq += e.joint_sq;
    all.position_sq += e.position_sq;
    all.position_max = std::max(all.position_max, e.position_max);
    all.n += e.n;
  }
  return all;
}

void print(const std::string& title, const std::map<std::string, Errors>& by_segment) {
  std::printf("%s\n%-12s %7s %12s %11s %12s %12s\n", title.c_str(), "segment", "frames", "orient RMS°",
              "joint RMS°", "pos RMS cm", "pos max cm");
  for (const auto& [name, e] : by_segment) {
    std::printf("%-12s %7zu %12.2f %11.2f %12.2f %12.2f\n", name.c_str(), e.n, e.orientation_rms(),
                e.joint_rms(), 100.0 * e.position_rms(), 100.0 * e.position_max);
  }
  const Errors all = total(by_segment);
  std::printf("%-12s %7zu %12.2f %11.2f %12.2f %12.2f\n", "all", all.n, all.orientation_rms(),
              all.joint_rms(), 100.0 * all.position_rms(), 100.0 * all.position_max);
}

/// Reads frames and the newest status until `done` says so or `seconds` pass.
class Listener {
 public:
  Listener(int domain, const server::ServerConfig& config)
      : participant_(domain, config.transport, "skeleton-proof"),
        frames_(participant_.make_reader<mocap::SkeletonFramePubSubType>(dds::kSkeletonTopic,
                                                                         config.topics.skeleton)),
        statuses_(participant_.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic,
                                                                          config.topics.status)) {}

  bool wait_for_daemon() { return dds::wait_for_writers(*frames_, 1, std::chrono::seconds(15)); }

  void poll() {
    mocap::SkeletonFrame frame;
    fdds::SampleInfo info;
    while (frames_->take_next_sample(&frame, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) frames.push_back({Clock::now(), frame});
    }
    mocap::ServerStatus s;
    while (statuses_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) status = s;
    }
  }

  /// Polls until a frame of the sim's time `sim_s` (its stamps: kStartStampNs + simulated time) arrived:
  /// the sim's own clock, whatever the load does to its pace.
  bool poll_until_sim_time(double sim_s, std::chrono::seconds timeout = std::chrono::seconds(120)) {
    const auto stamp = kStartStampNs + static_cast<std::int64_t>(sim_s * 1e9);
    const auto deadline = Clock::now() + timeout;
    while (frames.empty() || frames.back().frame.stamp_ns() < stamp) {
      if (Clock::now() >= deadline) return false;
      poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  /// Polls until a status arrived.
  bool poll_until_status(std::chrono::seconds timeout = std::chrono::seconds(15)) {
    const auto deadline = Clock::now() + timeout;
    while (!status && Clock::now() < deadline) {
      poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status.has_value();
  }

  /// Polls until `child` exits (its exit code) or `timeout` passes (nullopt).
  std::optional<int> poll_until_exit(ChildProcess& child, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      poll();
      if (auto rc = child.wait(std::chrono::milliseconds(10))) return rc;
    }
    return std::nullopt;
  }

  std::vector<Frame> frames;
  std::optional<mocap::ServerStatus> status;

 private:
  dds::Participant participant_;
  fdds::DataReader* frames_;
  fdds::DataReader* statuses_;
};

TEST(SkeletonProof, CalibratedBodyFollowsTheTruthSurvivesRestartAndResetsHeadingOnly) {
  const auto shm_before = fastdds_shm_files();
  const int domain = proof_domain();
  const auto dir =
      std::filesystem::temp_directory_path() / ("mocap-skeleton-proof-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Rig rig{dir, domain, lossless_config(dir)};
  const auto config = server::load_config(rig.config);

  // Run 1: warm up, calibrate, then the whole scripted minute.
  std::vector<Frame> run1;
  {
    ChildProcess daemon = start_daemon(rig, "mocapd1.log");
    Listener listener(domain, config);
    ASSERT_TRUE(listener.wait_for_daemon()) << daemon.output();
    ChildProcess sim = start_sim(rig, kWarmup1S, kWarmup1S + kScriptS, kHeading1Deg, "truth1");
    ASSERT_TRUE(listener.poll_until_sim_time(kCalibrateAtS)) << sim.output();
    // The pose is held until the script starts walking, which bends the knees.
    ChildProcess calibrate = run_command(rig, {"--timeout", "40", "calibrate"}, "calibrate.log");
    EXPECT_EQ(listener.poll_until_exit(calibrate, std::chrono::seconds(45)), 0) << calibrate.output();
    EXPECT_EQ(listener.poll_until_exit(sim, std::chrono::seconds(60)), 0) << sim.output();
    listener.poll();
    ASSERT_TRUE(listener.status.has_value());
    ASSERT_EQ(listener.status->actors().size(), 1u);
    EXPECT_EQ(listener.status->actors()[0].calibration(), mocap::CALIBRATION_DONE)
        << listener.status->actors()[0].calibration_message();
    daemon.signal(SIGTERM);
    EXPECT_EQ(daemon.wait(std::chrono::seconds(15)), 0) << daemon.output();
    run1 = std::move(listener.frames);
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "calibration.yaml"));
  const auto truth1 = read_truth(dir / "truth1.csv");
  // Calibrated once walking starts (5 s into the script) bends the knees; judge from 8 s to the end of the
  // minute, or from the first calibrated frame if that came later: a loaded machine (ASan, beside other
  // tests) takes seconds more of the sim's time to see the bend, and frames before it are not calibrated.
  const double calibrated_s = first_calibrated_s(run1);
  EXPECT_LT(calibrated_s, kWarmup1S + 15.0) << "calibrated within 10 s of the walk";
  const double judged_from_s = std::max(kWarmup1S + 8.0, calibrated_s);
  const auto errors1 =
      compare(run1, truth1, kHeading1Deg, judged_from_s, kWarmup1S + kScriptS, dir / "errors1.csv");
  char title[128];
  std::snprintf(title, sizeof title,
                "run 1: facing %.0f deg, calibrated at %.1f s of the script, judged %.1f..60 s", kHeading1Deg,
                calibrated_s - kWarmup1S, judged_from_s - kWarmup1S);
  print(title, errors1);
  ASSERT_EQ(errors1.size(), clients::kBodySegmentNames.size());
  for (const auto& [name, e] : errors1) {
    SCOPED_TRACE(name);
    EXPECT_GT(e.n, 500u);
    EXPECT_LT(e.orientation_rms(), 3.0);
    EXPECT_LT(e.joint_rms(), 3.0);
    EXPECT_LT(e.position_rms(), 0.02);
  }

  // Run 2: a new mocapd loads the calibration; the actor now faces elsewhere; a heading reset at 2 s.
  std::vector<Frame> run2;
  Clock::time_point reset_sent;
  Clock::time_point reset_done;
  {
    ChildProcess daemon = start_daemon(rig, "mocapd2.log");
    Listener listener(domain, config);
    ASSERT_TRUE(listener.wait_for_daemon()) << daemon.output();
    ASSERT_TRUE(listener.poll_until_status()) << daemon.output();
    ASSERT_EQ(listener.status->actors().size(), 1u);
    EXPECT_EQ(listener.status->actors()[0].calibration(), mocap::CALIBRATION_DONE)
        << listener.status->actors()[0].calibration_message();
    ChildProcess sim = start_sim(rig, kWarmup2S, kWarmup2S + 12.0, kHeading2Deg, "truth2");
    // Asked in the warm-up, so that it lands before the script moves.
    ASSERT_TRUE(listener.poll_until_sim_time(kResetAtS)) << sim.output();
    reset_sent = Clock::now();
    ChildProcess reset = run_command(rig, {"reset-heading"}, "reset.log");
    EXPECT_EQ(listener.poll_until_exit(reset, std::chrono::seconds(20)), 0) << reset.output();
    reset_done = Clock::now();
    EXPECT_EQ(listener.poll_until_exit(sim, std::chrono::seconds(30)), 0) << sim.output();
    listener.poll();
    daemon.signal(SIGTERM);
    EXPECT_EQ(daemon.wait(std::chrono::seconds(15)), 0) << daemon.output();
    run2 = std::move(listener.frames);
  }
  const auto truth2 = read_truth(dir / "truth2.csv");
  // The reset is where the pelvis's yaw jumps (by the 156° the actor turned) between two frames.
  const auto pelvis_yaw = [](const Frame& f) {
    for (const auto& s : f.frame.segments()) {
      if (s.segment() == "pelvis") return s.euler().yaw();
    }
    return 0.0;
  };
  const Frame* before = nullptr;
  const Frame* after = nullptr;
  const auto seconds_of = [](const Frame& f) {
    return static_cast<double>(f.frame.stamp_ns() - kStartStampNs) * 1e-9;
  };
  for (std::size_t i = 1; i < run2.size() && !after; ++i) {
    // The first frames come before every filter has started.
    if (seconds_of(run2[i - 1]) < 2.0) continue;
    if (std::abs(std::remainder(pelvis_yaw(run2[i]) - pelvis_yaw(run2[i - 1]), 2.0 * std::numbers::pi)) >
        20.0 * kDeg) {
      before = &run2[i - 1];
      after = &run2[i];
    }
  }
  ASSERT_TRUE(before && after) << "no heading reset seen in " << run2.size() << " frames";
  EXPECT_TRUE(before->received < reset_done && after->received > reset_sent);
  const double reset_s = seconds_of(*before);
  const double after_s = seconds_of(*after);
  ASSERT_GT(reset_s, 12.0) << "too early to judge the restarted filters";
  ASSERT_LT(after_s, kWarmup2S + kStillS) << "the reset must fall in the still pose";
  const auto before_reset =
      compare(run2, truth2, kHeading1Deg, 10.0, reset_s, dir / "errors2_before_reset.csv");
  print("run 2: restarted from the calibration file, facing " + std::to_string(kHeading2Deg) +
            " deg, before the heading reset",
        before_reset);
  for (const auto& [name, e] : before_reset) {
    SCOPED_TRACE(name);
    EXPECT_LT(e.orientation_rms(), 3.0);
    EXPECT_LT(e.joint_rms(), 3.0);
  }

  // The reset turns every segment by one rotation about the vertical, and the pelvis then faces +x.
  std::map<std::string, Quat> q_before;
  for (const auto& s : before->frame.segments()) q_before[s.segment().to_string()] = quat_of(s.orientation());
  std::optional<double> turn;
  for (const auto& s : after->frame.segments()) {
    SCOPED_TRACE(s.segment());
    const Eigen::Vector3d r = filters::rotation_vector(filters::quat_mul(
        quat_of(s.orientation()), filters::quat_conj(q_before.at(s.segment().to_string()))));
    EXPECT_LT(std::hypot(r.x(), r.y()) / kDeg, 0.5);
    if (!turn) turn = r.z();
    EXPECT_NEAR(r.z() / kDeg, *turn / kDeg, 0.5);
    if (s.segment() == "pelvis") {
      EXPECT_NEAR(s.euler().yaw() / kDeg, 0.0, 1.0);
    }
  }
  ASSERT_TRUE(turn.has_value());
  std::printf("heading reset turned the skeleton by %.1f deg (the actor turned by %.1f deg)\n", *turn / kDeg,
              std::remainder(kHeading1Deg - kHeading2Deg, 360.0));
  EXPECT_NEAR(*turn / kDeg, std::remainder(kHeading1Deg - kHeading2Deg, 360.0), 3.0);
  const auto after_reset =
      compare(run2, truth2, kHeading2Deg, after_s, kWarmup2S + 12.0, dir / "errors2_after_reset.csv");
  print("run 2: after the heading reset", after_reset);
  for (const auto& [name, e] : after_reset) {
    SCOPED_TRACE(name);
    EXPECT_LT(e.orientation_rms(), 3.0);
    EXPECT_LT(e.joint_rms(), 3.0);
    EXPECT_LT(e.position_rms(), 0.02);
  }

  expect_no_shm_leftovers(shm_before, domain);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mocap::test
