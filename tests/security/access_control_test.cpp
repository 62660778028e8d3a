// SPDX-License-Identifier: MIT
// Refused: a participant without credentials or with a certificate of another CA discovers none of
// mocapd's endpoints, receives nothing, and neither its samples nor its commands reach mocapd; a viewer's own
// stack refuses to publish commands or samples; and where a participant's stack skips its own check (as a
// modified one would), mocapd's check of its permissions refuses what its role does not grant: a sensor's
// command, an operator's samples. Every negative is a bounded wait while a positive control in the same setup
// matches.
#include <gtest/gtest.h>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <functional>

#include "CommandPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "SegmentStatePubSubTypes.h"
#include "ServerStatusPubSubTypes.h"
#include "mocap/dds/participant.hpp"
#include "mocap/dds/qos.hpp"
#include "mocap/dds/take.hpp"
#include "mocap/dds/topics.hpp"
#include "mocap/server/config.hpp"
#include "security_rig.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

/// A participant of the test with the identity of a configuration: what it gets of mocapd's output.
class Probe {
 public:
  Probe(int domain, const std::string& config_path)
      : config_(server::load_config(config_path)),
        participant_(domain, config_.transport, "probe"),
        status_(participant_.make_reader<mocap::ServerStatusPubSubType>(dds::kStatusTopic,
                                                                        config_.topics.status)),
        segment_(participant_.make_reader<mocap::SegmentStatePubSubType>(dds::kSegmentTopic,
                                                                         config_.topics.segment)) {}

  /// Takes what arrived until `done` holds for a status, or `timeout`; the newest status, if any.
  std::optional<mocap::ServerStatus> await(const std::function<bool(const mocap::ServerStatus&)>& done,
                                           std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    do {
      bool finished = false;
      received_ +=
          dds::take_available<mocap::ServerStatus>(*status_, [&](const mocap::ServerStatus& s, const auto&) {
            last_ = s;
            finished = finished || done(s);
          });
      received_ += dds::take_available<mocap::SegmentState>(*segment_, [](const auto&, const auto&) {});
      if (finished) return last_;
      std::this_thread::sleep_for(20ms);
    } while (std::chrono::steady_clock::now() < deadline);
    return last_;
  }
  /// mocapd's writers this participant matched (status and segment).
  [[nodiscard]] int matched() const {
    fdds::SubscriptionMatchedStatus status;
    fdds::SubscriptionMatchedStatus segment;
    status_->get_subscription_matched_status(status);
    segment_->get_subscription_matched_status(segment);
    return status.total_count + segment.total_count;
  }
  /// Samples taken so far, of both topics.
  [[nodiscard]] std::size_t received() const { return received_; }

 private:
  server::ServerConfig config_;
  dds::Participant participant_;
  fdds::DataReader* status_;
  fdds::DataReader* segment_;
  std::optional<mocap::ServerStatus> last_;
  std::size_t received_ = 0;
};

/// A participant with one writer that its own Access-Permissions judges as a writer of `claimed`, while
/// discovery announces it on `topic`: Fast DDS checks a new local writer by its "topic_name" property
/// when one is set. That is how a participant behaves whose stack skips its own check (modified, or
/// another implementation): only the remote side's check of its permissions is left.
template <class PubSub>
class ClaimingWriter {
 public:
  ClaimingWriter(int domain, const std::string& config_path, const std::string& topic,
                 const std::string& claimed, const dds::QosSpec& qos)
      : participant_(domain, server::load_config(config_path).transport, "claiming") {
    fdds::TypeSupport type(new PubSub());
    type.register_type(participant_.get());
    auto* t = participant_.get()->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* publisher = participant_.get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto writer_qos = dds::writer_qos(qos);
    writer_qos.properties().properties().emplace_back("topic_name", claimed);
    writer_ = t != nullptr && publisher != nullptr ? publisher->create_datawriter(t, writer_qos) : nullptr;
  }
  [[nodiscard]] fdds::DataWriter* get() const { return writer_; }

 private:
  dds::Participant participant_;  // deletes the topic, publisher and writer made on it
  fdds::DataWriter* writer_ = nullptr;
};

mocap::ImuSample sample(const std::string& sensor, std::uint32_t seq) {
  mocap::ImuSample s;
  s.sensor_id(sensor);
  s.seq(seq);
  s.stamp_ns(static_cast<std::int64_t>(seq + 1) * 10'000'000);
  s.gyro().x(0.01);
  s.accel().z(9.81);
  s.mag().x(0.2);
  s.mag().z(-0.4);
  return s;
}

std::uint64_t accepted(const mocap::ServerStatus& status, const std::string& sensor) {
  for (const auto& s : status.sensors()) {
    if (s.sensor_id() == sensor) return s.accepted();
  }
  return 0;
}

class AccessControl : public ::testing::Test {
 protected:
  /// mocapd with its identity on `domain`, its configuration in the scratch directory.
  void start(int domain) {
    domain_ = domain;
    yaml_ = replay_yaml();
    chain_ = std::make_unique<Chain>(dir_, domain, write_config(dir_.path(), "mocapd", yaml_, "mocapd"));
    chain_->start_daemon();
  }
  /// The configuration of `identity` of the PKI at `root`, written beside mocapd's.
  std::string config(const std::string& identity, const std::filesystem::path& root = pki()) {
    return write_config(dir_.path(), identity + "-" + root.filename().string(), yaml_, identity, root);
  }

  ScratchDir dir_;
  int domain_ = -1;
  std::string yaml_;
  std::unique_ptr<Chain> chain_;
};

TEST_F(AccessControl, StrangersNeitherDiscoverNorReceiveNorFeedMocapd) {
  start(security_domain(2));
  Probe viewer(domain_, config("viewer"));
  Probe unauthenticated(domain_, write_config(dir_.path(), "plain", yaml_, ""));
  Probe foreign(domain_, config("viewer", pki("other")));
  // Positive control: a viewer of mocapd's CA matches and reads its status.
  ASSERT_TRUE(viewer.await([](const auto&) { return true; }, 30s)) << chain_->daemon().output();

  // A sensor without credentials and a sensor of mocapd's CA publish at once; only the second is heard.
  const auto plain = server::load_config(dir_.path() / "plain.yaml");
  dds::Participant stranger(domain_, plain.transport, "stranger");
  auto* stranger_writer = stranger.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, plain.topics.imu);
  auto* stranger_commands =
      stranger.make_writer<mocap::CommandPubSubType>(dds::kCommandTopic, plain.topics.command);
  mocap::Command forged;
  forged.server("mocapd-replay");
  forged.id(9002);
  forged.kind(mocap::COMMAND_RESET_HEADING);
  const auto sensor_config = server::load_config(config("sensor"));
  dds::Participant sensor(domain_, sensor_config.transport, "sensor");
  auto* sensor_writer =
      sensor.make_writer<mocap::ImuSamplePubSubType>(dds::kImuTopic, sensor_config.topics.imu);
  ASSERT_TRUE(dds::wait_for_readers(*sensor_writer, 1, 30s));
  constexpr std::uint32_t kSamples = 300;
  for (std::uint32_t i = 0; i < kSamples; ++i) {
    auto mine = sample(kSensor, i);
    auto theirs = sample("broad2", i);
    stranger_writer->write(&mine);
    sensor_writer->write(&theirs);
    if (i % 50 == 0) stranger_commands->write(&forged);
    std::this_thread::sleep_for(10ms);
  }
  const auto status =
      viewer.await([](const mocap::ServerStatus& s) { return accepted(s, "broad2") == kSamples; }, 15s);
  ASSERT_TRUE(status);
  EXPECT_EQ(accepted(*status, "broad2"), kSamples) << "the control: a sensor of mocapd's CA is heard";
  EXPECT_EQ(accepted(*status, kSensor), 0U) << "a sensor without credentials was heard";
  EXPECT_NE(status->last_command_id(), forged.id()) << "a command without credentials was acted on";

  // Three seconds of mocapd publishing later, the strangers still have nothing.
  unauthenticated.await([](const auto&) { return false; }, 1s);
  foreign.await([](const auto&) { return false; }, 1s);
  EXPECT_GT(viewer.received(), 0U);
  EXPECT_EQ(unauthenticated.matched(), 0);
  EXPECT_EQ(unauthenticated.received(), 0U);
  EXPECT_EQ(foreign.matched(), 0);
  EXPECT_EQ(foreign.received(), 0U);
  fdds::PublicationMatchedStatus stranger_matched;
  stranger_writer->get_publication_matched_status(stranger_matched);
  EXPECT_EQ(stranger_matched.total_count, 0);
  stranger_commands->get_publication_matched_status(stranger_matched);
  EXPECT_EQ(stranger_matched.total_count, 0);
  chain_->stop_daemon();
  EXPECT_EQ(chain_->daemon().output().find("command 9002"), std::string::npos) << chain_->daemon().output();
}

TEST_F(AccessControl, OnlyAnOperatorCommandsAndOnlyASensorFeedsMocapd) {
  start(security_domain(3));
  const auto viewer_config = config("viewer");
  Probe viewer(domain_, viewer_config);
  ASSERT_TRUE(viewer.await([](const auto&) { return true; }, 30s)) << chain_->daemon().output();

  // A viewer's own stack refuses to make the writers its permissions do not grant.
  const std::string domain = std::to_string(domain_);
  ChildProcess command(
      {MOCAP_COMMAND_EXE, "--config", viewer_config, "--domain", domain, "--timeout", "10", "reset-heading"},
      dir_.path() / "viewer-command.log");
  EXPECT_EQ(command.wait(20s), 3) << command.output();
  EXPECT_NE(command.output().find("cannot create a writer on 'mocap/v2/command'"), std::string::npos)
      << command.output();
  const auto trial = std::filesystem::path(MOCAP_TEST_DATA_DIR) / "csv" / "static_level.csv";
  ChildProcess replay({MOCAP_REPLAY_EXE, "--config", viewer_config, "--domain", domain, "--speed", "max",
                       "--sensor", kSensor, trial.string()},
                      dir_.path() / "viewer-replay.log");
  EXPECT_EQ(replay.wait(20s), 3) << replay.output();
  EXPECT_NE(replay.output().find("cannot create a writer on 'mocap/imu'"), std::string::npos)
      << replay.output();

  // Writers whose own check is skipped: a sensor's command, an operator's samples (refused by mocapd);
  // made the same way with the role's own topic, an operator's command and a sensor's samples (the
  // controls, heard).
  const auto& topics = server::load_config(viewer_config).topics;
  const auto sensor_config = config("sensor");
  const auto operator_config = config("operator");
  ClaimingWriter<mocap::CommandPubSubType> sensor_command(domain_, sensor_config, dds::kCommandTopic,
                                                          dds::kImuTopic, topics.command);
  ClaimingWriter<mocap::ImuSamplePubSubType> operator_samples(domain_, operator_config, dds::kImuTopic,
                                                              dds::kCommandTopic, topics.imu);
  ClaimingWriter<mocap::CommandPubSubType> operator_command(domain_, operator_config, dds::kCommandTopic,
                                                            dds::kCommandTopic, topics.command);
  ClaimingWriter<mocap::ImuSamplePubSubType> sensor_samples(domain_, sensor_config, dds::kImuTopic,
                                                            dds::kImuTopic, topics.imu);
  for (auto* writer :
       {sensor_command.get(), operator_samples.get(), operator_command.get(), sensor_samples.get()}) {
    ASSERT_NE(writer, nullptr) << "a local check was not skipped";
  }
  ASSERT_TRUE(dds::wait_for_readers(*operator_command.get(), 1, 30s)) << chain_->daemon().output();
  ASSERT_TRUE(dds::wait_for_readers(*sensor_samples.get(), 1, 30s)) << chain_->daemon().output();
  EXPECT_FALSE(dds::wait_for_readers(*sensor_command.get(), 1, 3s));
  EXPECT_FALSE(dds::wait_for_readers(*operator_samples.get(), 1, 1s));

  mocap::Command forged;
  forged.server("mocapd-replay");
  forged.id(9001);
  forged.kind(mocap::COMMAND_RESET_HEADING);
  constexpr std::uint32_t kSamples = 300;
  for (std::uint32_t i = 0; i < kSamples; ++i) {
    auto refused = sample(kSensor, i);
    auto heard = sample("broad2", i);
    operator_samples.get()->write(&refused);
    sensor_samples.get()->write(&heard);
    if (i % 50 == 0) sensor_command.get()->write(&forged);
    std::this_thread::sleep_for(5ms);
  }
  mocap::Command real = forged;
  real.id(7001);
  const auto status = viewer.await(
      [&](const mocap::ServerStatus& s) {
        if (s.last_command_id() != real.id()) operator_command.get()->write(&real);  // until it is heard
        return s.last_command_id() == real.id() && accepted(s, "broad2") == kSamples;
      },
      20s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->last_command_id(), real.id()) << "the control: an operator's command is acted on";
  EXPECT_EQ(accepted(*status, "broad2"), kSamples) << "the control: a sensor's samples are heard";
  EXPECT_EQ(accepted(*status, kSensor), 0U) << "an operator's samples were heard";
  chain_->stop_daemon();

  const std::string log = chain_->daemon().output();
  EXPECT_EQ(log.find("command 9001"), std::string::npos) << log;
  EXPECT_NE(log.find("command 7001 (1) from writer "), std::string::npos) << log;
  EXPECT_NE(log.find(", certificate subject '/O=mocap/CN=operator': done"), std::string::npos) << log;
  // Fast DDS says why: the remote writers' topics are not in their grants (its log, on mocapd's stdout).
  EXPECT_NE(log.find("mocap/v2/command topic not found in allow rule"), std::string::npos) << log;
  EXPECT_NE(log.find("mocap/imu topic not found in allow rule"), std::string::npos) << log;
}

}  // namespace
}  // namespace mocap::test
