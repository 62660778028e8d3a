// SPDX-License-Identifier: MIT
// Label "dds": two actors in one mocapd (config/two_actors.yaml: a full body and an upper body, each from
// its own file), each played by its own mocap-sim, over SHM. Calibrating one leaves the other's mountings
// untouched, a heading reset addressed to one turns only that one, each actor's frames carry its own
// segments, and a command for an actor the daemon does not have is refused. With workers (server.workers),
// every estimate of either actor is, bit for bit, the one the ingest thread alone makes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "child_process.hpp"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/filters/quaternion.hpp"
#include "mocap/server/calibration_file.hpp"
#include "mocap/server/config.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;

const std::filesystem::path kConfigDir = MOCAP_CONFIG_DIR;

int two_actors_domain() { return kTwoActorsDomains.at(0); }
int workers_domain() { return kTwoActorsDomains.at(1); }

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `text` with its one `from` replaced by `to` (a test configuration's edit; throws if `from` is absent).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("no '" + from + "' to replace");
  return text.replace(at, from.size(), to);
}

/// The example configuration and its actors' files, copied to `dir` so that the test's domain and state
/// folder stay its own, its main file edited by `edit`; actor2 publishes no estimate per sample
/// (skeleton.segment_per_sample: false) unless `actor2_per_sample`.
std::filesystem::path copy_config(const std::filesystem::path& dir,
                                  const std::function<std::string(std::string)>& edit = {},
                                  bool actor2_per_sample = false) {
  std::filesystem::create_directories(dir / "actors");
  const std::string main = file_bytes(kConfigDir / "two_actors.yaml");
  std::ofstream(dir / "two_actors.yaml") << (edit ? edit(main) : main);
  std::filesystem::copy_file(kConfigDir / "actors/actor1.yaml", dir / "actors/actor1.yaml");
  std::string actor2 = file_bytes(kConfigDir / "actors/actor2.yaml");
  const std::string name = "  name: actor2\n";
  if (!actor2_per_sample) actor2.insert(actor2.find(name) + name.size(), "  segment_per_sample: false\n");
  std::ofstream(dir / "actors/actor2.yaml") << actor2;
  return dir / "two_actors.yaml";
}

/// Every field of an estimate, its numbers as the exact bits (hexadecimal floating point).
std::string exact(const mocap::SegmentState& e) {
  std::string out = e.sensor_id().to_string();
  char field[64];
  const auto add = [&](double v) {
    std::snprintf(field, sizeof field, " %a", v);
    out += field;
  };
  std::snprintf(field, sizeof field, " %" PRId64, e.stamp_ns());
  out += field;
  for (const auto* q : {&e.orientation(), &e.joint()}) {
    for (const double v : {q->w(), q->x(), q->y(), q->z()}) add(v);
  }
  for (const auto* euler : {&e.euler(), &e.joint_euler()}) {
    for (const double v : {euler->yaw(), euler->pitch(), euler->roll()}) add(v);
  }
  for (const auto* p : {&e.position(), &e.end()}) {
    for (const double v : {p->x(), p->y(), p->z()}) add(v);
  }
  std::snprintf(field, sizeof field, " %d%d%d%d %d %" PRIu64 " %" PRIu64, e.calibrated(), e.at_rest(),
                e.mag_rejected(), e.accel_gated(), static_cast<int>(e.health()), e.accepted(), e.rejected());
  return out + field;
}

/// What the test sees of mocapd: its latest status, each actor's latest frame, which actors' estimates came
/// per sample, and each actor's segment batches.
class Listener {
 public:
  /// `segment`: the QoS of its mocap/v2/segment reader (mocapd's is the configuration's topics.segment).
  Listener(int domain, const dds::TransportSpec& transport, const dds::QosSpec& segment = {})
      : participant_(domain, transport, "two-actors-test"),
        status_(participant_.make_reader<mocap::ServerStatusPubSubType>(
            dds::kStatusTopic,
            {.reliability = dds::Reliability::kReliable, .durability = dds::Durability::kTransientLocal})),
        frames_(participant_.make_reader<mocap::SkeletonFramePubSubType>(
            dds::kSkeletonTopic, {.reliability = dds::Reliability::kReliable,
                                  .depth = 4,
                                  .durability = dds::Durability::kTransientLocal})),
        segment_(participant_.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic, segment)),
        segments_(
            participant_.make_reader<mocap::SegmentBatchPubSubType>(dds::kSegmentBatchTopic, {.depth = 8})) {
    for (auto* reader : {status_, frames_, segment_, segments_}) {
      reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      waitset_.attach_condition(reader->get_statuscondition());
    }
  }

  /// Takes what arrived, waiting up to 100 ms for something; until `done` holds or `timeout` passed.
  bool until(const std::function<bool()>& done, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      dds::take_available<mocap::ServerStatus>(*status_, [&](const mocap::ServerStatus& s, const auto&) {
        if (s.server() == "mocapd") status = s;
      });
      dds::take_available<mocap::SkeletonFrame>(
          *frames_, [&](const mocap::SkeletonFrame& f, const auto&) { frames[f.actor().to_string()] = f; });
      dds::take_available<mocap::SegmentState>(*segment_, [&](const mocap::SegmentState& e, const auto&) {
        ++per_sample[e.actor().to_string()];
        estimates[e.actor().to_string() + "/" + e.segment().to_string()].push_back(exact(e));
      });
      dds::take_available<mocap::SegmentBatch>(*segments_, [&](const mocap::SegmentBatch& b, const auto&) {
        Batches& mine = batches[b.actor().to_string()];
        ++mine.received;
        mine.last = b.batch();
        for (const auto& e : b.segments()) mine.segments.insert(e.segment().to_string());
        mine.largest = std::max(mine.largest, b.segments().size());
      });
      if (done()) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      fdds::ConditionSeq active;
      waitset_.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    }
  }

  /// Listens until `process` exits: its exit code, or nullopt when it is still running after `timeout`.
  std::optional<int> until_exit(ChildProcess& process, std::chrono::seconds timeout) {
    std::optional<int> code;
    until([&] { return (code = process.wait(std::chrono::milliseconds(0))).has_value(); }, timeout);
    return code;
  }

  /// The calibration state of `actor` in the latest status; nullopt when the status does not name it.
  [[nodiscard]] std::optional<mocap::CalibrationState> calibration(const std::string& actor) const {
    if (!status) return std::nullopt;
    for (const auto& a : status->actors()) {
      if (a.actor() == actor) return a.calibration();
    }
    return std::nullopt;
  }

  /// Every segment of `actor`'s latest frame calibrated (false without a frame).
  [[nodiscard]] bool all_calibrated(const std::string& actor) const {
    const auto f = frames.find(actor);
    if (f == frames.end() || f->second.segments().empty()) return false;
    for (const auto& s : f->second.segments()) {
      if (!s.calibrated()) return false;
    }
    return true;
  }

  std::optional<mocap::ServerStatus> status;
  std::map<std::string, mocap::SkeletonFrame> frames;
  std::map<std::string, std::uint64_t> per_sample;  ///< SegmentStates received, by actor
  /// Each SegmentState received, exact(), by "actor/segment" in the order received.
  std::map<std::string, std::vector<std::string>> estimates;
  struct Batches {
    std::uint64_t received = 0;
    std::uint64_t last = 0;  ///< SegmentBatch.batch of the latest
    std::size_t largest = 0;
    std::set<std::string> segments;
  };
  std::map<std::string, Batches> batches;

 private:
  dds::Participant participant_;
  fdds::DataReader* status_;
  fdds::DataReader* frames_;
  fdds::DataReader* segment_;
  fdds::DataReader* segments_;
  fdds::WaitSet waitset_;
};

class TwoActors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("mocap-two-actors-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    config_ = copy_config(dir_);
    // mocapd's default calibration files: <state>/mocapd/mocapd.<actor>.calibration.yaml.
    const char* state = std::getenv("XDG_STATE_HOME");
    if (state != nullptr) saved_state_ = state;
    setenv("XDG_STATE_HOME", (dir_ / "state").c_str(), 1);
  }
  void TearDown() override {
    if (saved_state_) {
      setenv("XDG_STATE_HOME", saved_state_->c_str(), 1);
    } else {
      unsetenv("XDG_STATE_HOME");
    }
    std::filesystem::remove_all(dir_);
  }

  [[nodiscard]] std::filesystem::path calibration_file(const std::string& actor) const {
    return dir_ / "state" / "mocapd" / ("mocapd." + actor + ".calibration.yaml");
  }

  ChildProcess run(const std::string& exe, std::vector<std::string> args, const std::string& log) const {
    std::vector<std::string> argv{exe, "--config", config_.string(), "--domain", std::to_string(domain_)};
    argv.insert(argv.end(), args.begin(), args.end());
    return ChildProcess(argv, dir_ / log);
  }

  std::filesystem::path dir_;
  std::filesystem::path config_;
  int domain_ = two_actors_domain();
  std::optional<std::string> saved_state_;
};

TEST_F(TwoActors, EachIsCalibratedAndTurnedOnItsOwn) {
  // actor2 starts calibrated from its file (mountings of its own, heading 0.3 rad); actor1 does not.
  server::Calibration actor2_calibration{"npose", 0.3, {}};
  for (int i = 1; i <= 11; ++i) {
    actor2_calibration.mountings[(i < 10 ? "a2-imu-0" : "a2-imu-") + std::to_string(i)] =
        filters::Quat(std::cos(0.01 * i), 0.0, std::sin(0.01 * i), 0.0);
  }
  server::save_calibration(calibration_file("actor2"), actor2_calibration);
  const std::string actor2_before = file_bytes(calibration_file("actor2"));

  Listener listener(domain_, server::load_config(config_).transport);
  ChildProcess mocapd = run(MOCAPD_EXE, {}, "mocapd.log");
  ASSERT_TRUE(wait_for_output(mocapd, "running: 28 segments")) << mocapd.output();
  // Each actor its own sim, seed and facing; at twice real time, standing still first. actor1 stands in the
  // N-pose for 12 + 5 s of its time (8.5 s here), so that its calibration, commanded once the checks below
  // are done (4 s here in a normal build, later under the sanitizers, past the end of a 2 s warm-up), finds
  // the pose held; its knees bend when it starts walking, well within the calibration's 30 s.
  ChildProcess sim1 = run(
      MOCAP_SIM_EXE,
      {"--actor", "actor1", "--speed", "2", "--warmup", "12", "--seed", "5", "--heading", "70"}, "sim1.log");
  ChildProcess sim2 = run(
      MOCAP_SIM_EXE,
      {"--actor", "actor2", "--speed", "2", "--warmup", "2", "--seed", "6", "--heading", "-20"}, "sim2.log");

  // Both actors stream, each with its own segments; only actor2 is calibrated.
  ASSERT_TRUE(listener.until(
      [&] {
        return listener.frames.size() == 2 && listener.calibration("actor1") == mocap::CALIBRATION_NONE &&
               listener.calibration("actor2") == mocap::CALIBRATION_DONE && listener.all_calibrated("actor2");
      },
      std::chrono::seconds(30)))
      << mocapd.output();
  EXPECT_EQ(listener.frames.at("actor1").segments().size(), 17u);
  EXPECT_EQ(listener.frames.at("actor2").segments().size(), 11u);
  EXPECT_EQ(listener.frames.at("actor2").segments()[0].sensor_id(), "a2-imu-01");
  EXPECT_FALSE(listener.all_calibrated("actor1"));
  EXPECT_FALSE(std::filesystem::exists(calibration_file("actor1")));
  // Estimates per sample of actor1 only (actor2 has segment_per_sample: false); both actors' batches, one per
  // ingest turn, of the actor's own segments.
  ASSERT_TRUE(listener.until(
      [&] {
        // More than one batch each: one per ingest turn, not one in all.
        return listener.batches["actor1"].segments.size() == 17 &&
               listener.batches["actor2"].segments.size() == 11 && listener.batches["actor1"].received > 1 &&
               listener.batches["actor2"].received > 1 && listener.per_sample["actor1"] > 0;
      },
      std::chrono::seconds(20)));
  EXPECT_EQ(listener.per_sample.count("actor2"), 0u);
  for (const auto& actor : server::load_config(config_).actors) {
    const auto& mine = listener.batches[actor.skeleton.name];
    std::set<std::string> own;  // the batches carry the actor's own segments, and each once
    for (const auto& segment : actor.skeleton.segments) own.insert(segment.name);
    EXPECT_EQ(mine.segments, own) << actor.skeleton.name;
    EXPECT_LE(mine.largest, own.size()) << actor.skeleton.name;
  }

  // Calibrating actor1 (its sim holds the N-pose, then walks): actor1 done, actor2's file untouched.
  ChildProcess calibrate =
      run(MOCAP_COMMAND_EXE, {"--actor", "actor1", "--timeout", "60", "calibrate"}, "calibrate.log");
  const std::optional<int> calibrated = listener.until_exit(calibrate, std::chrono::seconds(70));
  ASSERT_TRUE(calibrated.has_value()) << calibrate.output() << mocapd.output();
  ASSERT_EQ(*calibrated, 0) << calibrate.output() << mocapd.output();
  ASSERT_TRUE(listener.until([&] { return listener.all_calibrated("actor1"); }, std::chrono::seconds(10)));
  EXPECT_EQ(listener.calibration("actor1"), mocap::CALIBRATION_DONE);
  EXPECT_EQ(listener.calibration("actor2"), mocap::CALIBRATION_DONE);
  ASSERT_TRUE(std::filesystem::exists(calibration_file("actor1")));
  EXPECT_EQ(file_bytes(calibration_file("actor2")), actor2_before) << "calibrating actor1 changed actor2's";
  const std::string actor1_calibrated = file_bytes(calibration_file("actor1"));

  // A heading reset of actor2 turns actor2 only: its heading changes, its mountings and actor1's file stay.
  ChildProcess reset = run(MOCAP_COMMAND_EXE, {"--actor", "actor2", "reset-heading"}, "reset.log");
  const std::optional<int> reset_done = listener.until_exit(reset, std::chrono::seconds(30));
  ASSERT_TRUE(reset_done.has_value()) << reset.output() << mocapd.output();
  EXPECT_EQ(*reset_done, 0) << reset.output();
  const auto actor2_after = server::load_calibration(calibration_file("actor2"));
  ASSERT_TRUE(actor2_after.has_value());
  EXPECT_GT(std::abs(actor2_after->heading_rad - actor2_calibration.heading_rad), 1e-6);
  EXPECT_EQ(actor2_after->mountings.size(), actor2_calibration.mountings.size());
  for (const auto& [sensor, q] : actor2_calibration.mountings) {
    EXPECT_LT(filters::angle_between(actor2_after->mountings.at(sensor), q), 1e-9) << sensor;
  }
  EXPECT_EQ(file_bytes(calibration_file("actor1")), actor1_calibrated)
      << "a reset of actor2 changed actor1's";

  // An actor the daemon does not have: refused (exit 6), nothing changes.
  ChildProcess nobody = run(MOCAP_COMMAND_EXE, {"--actor", "actor3", "reset-heading"}, "nobody.log");
  const std::optional<int> refused = listener.until_exit(nobody, std::chrono::seconds(30));
  ASSERT_TRUE(refused.has_value()) << nobody.output() << mocapd.output();
  EXPECT_EQ(*refused, 6) << nobody.output();
  EXPECT_NE(nobody.output().find("no actor 'actor3'"), std::string::npos) << nobody.output();
  EXPECT_EQ(file_bytes(calibration_file("actor1")), actor1_calibrated);

  sim1.signal(SIGTERM);
  sim2.signal(SIGTERM);
  EXPECT_TRUE(sim1.wait(std::chrono::seconds(15)).has_value());
  EXPECT_TRUE(sim2.wait(std::chrono::seconds(15)).has_value());
  mocapd.signal(SIGTERM);
  EXPECT_EQ(mocapd.wait(std::chrono::seconds(15)), 0) << mocapd.output();
}

/// Both actors played for 4 s of simulated time (each its own seed) into a mocapd with `workers`, every
/// per-sample estimate recorded: reliable keep_all in and out, so that no sample is lost on the way and two
/// runs see the same input.
std::map<std::string, std::vector<std::string>> estimates_with_workers(const std::filesystem::path& dir,
                                                                       int workers, std::string& log) {
  const auto config = copy_config(
      dir,
      [&](std::string yaml) {
        yaml = replaced(yaml, "stale_after_s: 0.5 }",
                        "stale_after_s: 0.5, workers: " + std::to_string(workers) + " }");
        yaml = replaced(yaml, "imu_batch: { reliability: best_effort, history: keep_last, depth: 32 }",
                        "imu_batch: { reliability: reliable, history: keep_all, depth: 32 }");
        return replaced(yaml, "segment:  { reliability: best_effort, history: keep_last, depth: 1 }",
                        "segment:  { reliability: reliable, history: keep_all, depth: 256 }");
      },
      true);
  const server::ServerConfig loaded = server::load_config(config);
  Listener listener(workers_domain(), loaded.transport, loaded.topics.segment);
  const auto run = [&](const std::string& exe, std::vector<std::string> args, const std::string& name) {
    std::vector<std::string> argv{exe, "--config", config.string(), "--domain",
                                  std::to_string(workers_domain())};
    argv.insert(argv.end(), args.begin(), args.end());
    return ChildProcess(argv, dir / name);
  };
  ChildProcess mocapd = run(MOCAPD_EXE, {}, "mocapd.log");
  EXPECT_TRUE(wait_for_output(mocapd, "running: 28 segments")) << mocapd.output();
  // What mocapd writes before its writer matched the listener's reader would be lost to it.
  EXPECT_TRUE(listener.until([&] { return listener.status && listener.status->segment_readers() >= 1; },
                             std::chrono::seconds(20)))
      << mocapd.output();
  ChildProcess sim1 =
      run(MOCAP_SIM_EXE, {"--actor", "actor1", "--speed", "2", "--duration", "4", "--seed", "5"}, "sim1.log");
  ChildProcess sim2 =
      run(MOCAP_SIM_EXE, {"--actor", "actor2", "--speed", "2", "--duration", "4", "--seed", "6"}, "sim2.log");
  EXPECT_EQ(listener.until_exit(sim1, std::chrono::seconds(60)), 0) << sim1.output();
  EXPECT_EQ(listener.until_exit(sim2, std::chrono::seconds(60)), 0) << sim2.output();
  mocapd.signal(SIGTERM);  // drains, and waits for the listener's acknowledgements
  EXPECT_EQ(listener.until_exit(mocapd, std::chrono::seconds(30)), 0) << mocapd.output();
  listener.until([] { return true; }, std::chrono::seconds(0));  // what arrived before mocapd ended
  log = mocapd.output();
  return listener.estimates;
}

TEST_F(TwoActors, WorkersEstimateBitForBitAsTheIngestThreadAlone) {
  std::string alone_log;
  std::string workers_log;
  const auto alone = estimates_with_workers(dir_ / "workers-0", 0, alone_log);
  const auto workers = estimates_with_workers(dir_ / "workers-2", 2, workers_log);
  EXPECT_EQ(alone_log.find("workers filter"), std::string::npos) << alone_log;
  EXPECT_NE(workers_log.find("2 workers filter the 2 actors"), std::string::npos) << workers_log;
  // Every segment of both actors, each estimate of its 400 samples (4 s at 100 Hz).
  ASSERT_EQ(alone.size(), 28u);
  for (const auto& [segment, estimates] : alone) {
    EXPECT_EQ(estimates.size(), 400u) << segment;
    const auto other = workers.find(segment);
    ASSERT_NE(other, workers.end()) << segment;
    ASSERT_EQ(other->second.size(), estimates.size()) << segment;
    const auto differs = std::mismatch(estimates.begin(), estimates.end(), other->second.begin());
    EXPECT_EQ(differs.first, estimates.end())
        << segment << " estimate " << (differs.first - estimates.begin()) << ": " << *differs.first << " vs "
        << *differs.second;
  }
  EXPECT_EQ(workers.size(), alone.size());
}

}  // namespace
}  // namespace mocap::test
