// SPDX-License-Identifier: MIT
// Authenticated and encrypted: mocapd, a sensor (mocap-replay) and a viewer (mocap-record), each with its
// own identity, over UDP on 127.0.0.1. A BROAD trial comes out as mocap-eval computes it offline and bit
// for bit as the same chain without security; an eavesdropper on lo sees neither a segment name nor a
// sensor id, and topic names only in the authentication handshakes' permissions documents; the same chain
// without security shows all three in clear (the control that proves the capture can see them).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "mocap/server/config.hpp"
#include "security_rig.hpp"
#include "wire_capture.hpp"

namespace mocap::test {
namespace {

const std::string kSegmentTopic = "mocap/v2/segment";

/// The offline estimate of `trial` with the filter of `config` (mocap-eval --out).
std::filesystem::path evaluate_offline(const std::filesystem::path& trial, const std::string& config,
                                       const std::filesystem::path& dir) {
  const std::string filter(filters::filter_name(server::load_config(config).filter));
  ChildProcess eval({MOCAP_EVAL_EXE, "--filter", filter, "--out", (dir / "eval").string(), trial.string()},
                    dir / "eval.log");
  EXPECT_EQ(eval.wait(std::chrono::seconds(60)), 0) << eval.output();
  return dir / "eval" / trial.filename();
}

class SecureChain : public ::testing::Test {
 protected:
  void SetUp() override { MOCAP_REQUIRE(broad_missing("02_undisturbed_slow_rotation_B.csv")); }

  /// Replays `trial` (`rows` samples) from mocap-replay through mocapd to mocap-record, each with its own
  /// identity when `secure`; returns the recorded CSV.
  std::filesystem::path run_chain(const ScratchDir& dir, int domain, const std::filesystem::path& trial,
                                  std::size_t rows, bool secure) {
    const std::string yaml = replay_yaml();
    const auto daemon = write_config(dir.path(), "mocapd", yaml, secure ? "mocapd" : "");
    const auto viewer = write_config(dir.path(), "viewer", yaml, secure ? "viewer" : "");
    const auto sensor = write_config(dir.path(), "sensor", yaml, secure ? "sensor" : "");
    Chain chain(dir, domain, daemon);
    chain.set_client_configs(viewer, sensor);
    chain.start_daemon();
    auto& record = chain.start_record(kSegment, rows);
    EXPECT_EQ(chain.replay({{kSensor, trial}}), 0);
    EXPECT_EQ(record.wait(std::chrono::seconds(60)), 0) << record.output();
    chain.stop_daemon();
    return chain.recorded(kSegment);
  }
};

TEST_F(SecureChain, BroadReplayMatchesOfflineAndIsUnreadableOnTheWire) {
  ScratchDir dir;
  const int domain = security_domain(0);
  const auto trial = broad_dir() / "02_undisturbed_slow_rotation_B.csv";
  const std::size_t rows = clients::read_trial_csv(trial).rows.size();
  WireCapture capture(domain, {kSegment, kSensor, kSegmentTopic});
  MOCAP_REQUIRE(capture.error());
  const auto recorded = run_chain(dir, domain, trial, rows, true);
  // The tolerance of the chain without security (tests/dds/pipeline_test.cpp): mocap-eval's arithmetic
  // differs from mocapd's in the last bit; the next test compares with the chain without security.
  expect_same_orientations(recorded, evaluate_offline(trial, dir.path() / "mocapd.yaml", dir.path()), 1e-9);

  const auto seen = capture.counts();
  // Every sample crossed lo, encrypted: ImuSample and SegmentState are each above 100 bytes.
  EXPECT_GT(seen.bytes, rows * 200) << seen.datagrams << " datagrams";
  EXPECT_EQ(seen.hits[0], 0U) << "segment name " << kSegment << " in clear";
  EXPECT_EQ(seen.hits[1], 0U) << "sensor id " << kSensor << " in clear";
  EXPECT_EQ(seen.hits[2], 0U) << "topic name " << kSegmentTopic << " in clear outside the handshakes";
  EXPECT_EQ(seen.drops, 0U) << "the capture missed datagrams";
  // What is in clear by design: the authentication handshakes carry each side's signed permissions
  // document (topic names, subjects), never a sample.
  EXPECT_GT(seen.handshakes, 0U) << "no PKI-DH handshake seen: the capture is blind";
  EXPECT_GT(seen.handshake_hits[2], 0U) << "the permissions documents in the handshakes name the topics";
  EXPECT_EQ(seen.handshake_hits[0] + seen.handshake_hits[1], 0U);
}

TEST_F(SecureChain, WithoutSecurityTheNamesAreOnTheWireAndTheResultsAreTheSame) {
  ScratchDir plain_dir;
  ScratchDir secure_dir;
  const int domain = security_domain(1);
  const std::size_t rows = 2000;
  const auto trial =
      head_of(broad_dir() / "02_undisturbed_slow_rotation_B.csv", rows, plain_dir.path() / "head.csv");
  WireCapture capture(domain, {kSegment, kSensor, kSegmentTopic});
  MOCAP_REQUIRE(capture.error());
  const auto plain = run_chain(plain_dir, domain, trial, rows, false);
  // The control of the capture: the same needles are found in every sample without security.
  const auto seen = capture.counts();
  EXPECT_GE(seen.hits[0], rows) << "segment name: one SegmentState per sample";
  EXPECT_GE(seen.hits[1], rows) << "sensor id: one ImuSample per sample";
  EXPECT_GT(seen.hits[2], 0U) << "topic name in discovery";
  EXPECT_EQ(seen.handshakes, 0U);

  // The same trial with security, on the same domain once the plain chain has stopped: every row equal.
  const auto secure = run_chain(secure_dir, domain, trial, rows, true);
  expect_same_orientations(secure, plain, 0.0);
}

}  // namespace
}  // namespace mocap::test
