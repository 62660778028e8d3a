// SPDX-License-Identifier: MIT
// Payloads that do not decode, from a writer that does not follow the IDL (a foreign or broken DDS stack):
// a foreign CDR encapsulation, which makes fastddsgen 2.3's deserialize() throw out of take(), and a
// truncated sample, which it half-writes and returns false for, a result Fast DDS 2.9's take() ignores, so
// the reader would get the rest of its fields from an older sample. The writer here is Fast DDS with a
// type support of its own that sends whatever bytes it is given under mocap's type names. Every reader
// must drop such a sample and go on; mocapd counts the ones on mocap/imu as invalid, and on mocap/imu_batch
// also batches over the IDL's bound and with ids that the generated code would cut at a NUL.
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <string>
#include <vector>

#include "mocap/dds/qos.hpp"
#include "reliability_support.hpp"

namespace mocap::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

/// A type support that publishes a byte vector as it is, under the name of a keyed mocap type.
class RawPayloadType final : public fdds::TopicDataType {
 public:
  explicit RawPayloadType(const std::string& type_name) {
    setName(type_name.c_str());
    m_typeSize = 65536;
    m_isGetKeyDefined = true;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<const std::vector<std::uint8_t>*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(SerializedPayload_t* /*payload*/, void* /*data*/) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<std::uint32_t>(static_cast<std::vector<std::uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<std::uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<std::uint8_t>*>(data); }
  bool getKey(void* /*data*/, InstanceHandle_t* handle, bool /*force_md5*/) override {
    std::memset(handle->value, 0x5a, sizeof handle->value);
    return true;
  }
};

/// `sample` as its type support serialises it (encapsulation included).
template <class PubSub, class T>
std::vector<std::uint8_t> serialized(T sample) {
  PubSub type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

/// A payload in an encapsulation that is not XCDR1 (the imu_sample fuzzer's find: 0xe0 ...).
std::vector<std::uint8_t> foreign_encapsulation() {
  std::vector<std::uint8_t> bytes(64, 0x3f);
  bytes[0] = 0xe0;
  return bytes;
}

/// Writes raw payloads on `topic` under `type_name`, with the QoS of the readers it targets, from a
/// participant of its own (the type name may be registered with the real type support in the test's).
class RawWriter {
 public:
  RawWriter(int domain, const server::ServerConfig& config, const std::string& topic,
            const std::string& type_name, const dds::QosSpec& qos)
      : participant_(domain, config.transport, "raw-writer") {
    auto* dp = participant_.get();
    fdds::TypeSupport type(new RawPayloadType(type_name));
    if (type.register_type(dp) != ReturnCode_t::RETCODE_OK) throw dds::DdsError("register " + type_name);
    auto* t = dp->create_topic(topic, type_name, fdds::TOPIC_QOS_DEFAULT);
    auto* publisher = dp->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    writer_ = publisher->create_datawriter(t, dds::writer_qos(qos));
    if (writer_ == nullptr) throw dds::DdsError("raw writer on " + topic);
  }
  bool wait_for_readers(int count) { return dds::wait_for_readers(*writer_, count, 20s); }
  bool send(std::vector<std::uint8_t> bytes) { return writer_->write(&bytes); }

 private:
  dds::Participant participant_;
  fdds::DataWriter* writer_ = nullptr;
};

/// The test's two participants (its own and the raw writer's) talk over the transport, not Fast DDS 2.9's
/// intraprocess path, whose teardown crashed once under ASan (SEGV in StatefulWriter::intraprocess_gap while
/// a participant was deleted; docs/reliability.md, "Sanitizers"). mocap's programs have one participant each.
void without_intraprocess() {
  eprosima::fastrtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
}

/// mocapd on test `index`'s domain with the two-segment configuration, and the test's own participant
/// with a probe of its status.
struct ServedDaemon {
  ServedDaemon(int index, const std::string& participant_name)
      : domain(reliability_domain(index)),
        config_path(write_config(dir.path())),
        config(server::load_config(config_path)),
        daemon(start_mocapd(dir.path(), config_path, domain, dir.path() / "calibration.yaml")),
        participant(domain, config.transport, participant_name),
        status(participant, config) {}
  ScratchDir dir;
  int domain;
  std::string config_path;
  server::ServerConfig config;
  std::unique_ptr<ChildProcess> daemon;
  dds::Participant participant;
  StatusProbe status;
};

mocap::Command command(std::uint32_t id, mocap::CommandKind kind, const std::string& argument) {
  mocap::Command c;
  c.server(kServer);
  c.id(id);
  c.kind(kind);
  c.argument(argument);
  return c;
}

// mocapd's command reader: a foreign encapsulation and a command cut after its id (the calibrate it would
// become, with the kind of the sample before it or of none) are dropped; the next command is answered.
TEST(UndecodablePayload, CommandsThatDoNotDecodeAreDroppedAndTheNextIsAnswered) {
  without_intraprocess();
  ServedDaemon served(20, "undecodable-command-test");
  const int domain = served.domain;
  const auto& config = served.config;
  auto& daemon = served.daemon;
  auto& status = served.status;
  ASSERT_TRUE(status.await([](const auto&) { return true; }, 20s)) << daemon->output();

  RawWriter writer(domain, config, dds::kCommandTopic, "mocap::Command", config.topics.command);
  ASSERT_TRUE(writer.wait_for_readers(1)) << daemon->output();
  auto good = serialized<mocap::CommandPubSubType>(command(7, mocap::COMMAND_RECORD_START, "take-7"));
  ASSERT_TRUE(writer.send(good));
  ASSERT_TRUE(status.await([](const auto& s) { return s.last_command_id() == 7; }, 15s))
      << describe(status.last()) << daemon->output();

  ASSERT_TRUE(writer.send(foreign_encapsulation()));
  auto cut = serialized<mocap::CommandPubSubType>(command(8, mocap::COMMAND_RECORD_STOP, ""));
  // encapsulation (4), server: length (4) + "mocapd-rel\0" (11) + padding (1), id (4): no kind, actor or
  // argument.
  cut.resize(24);
  ASSERT_TRUE(writer.send(cut));
  ASSERT_TRUE(writer.send(serialized<mocap::CommandPubSubType>(command(9, mocap::COMMAND_RECORD_STOP, ""))));
  const auto answered = status.await([](const auto& s) { return s.last_command_id() == 9; }, 15s);
  ASSERT_TRUE(answered) << describe(status.last()) << daemon->output();
  EXPECT_EQ(answered->last_command_result().to_string(), "done");
  EXPECT_FALSE(answered->recording());
  EXPECT_EQ(answered->take().to_string(), "take-7");
  EXPECT_TRUE(daemon->running()) << daemon->output();
  EXPECT_EQ(daemon->output().find("command 8 "), std::string::npos) << daemon->output();
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
}

// mocapd's mocap/imu reader: a configured sensor's sample cut after its id and seq (its gyro, accel and
// stamp would be an older sample's) and one in a foreign encapsulation are counted invalid; the sensor's
// real samples go on being accepted.
TEST(UndecodablePayload, ImuSamplesThatDoNotDecodeAreCountedInvalid) {
  without_intraprocess();
  ServedDaemon served(21, "undecodable-imu-test");
  const int domain = served.domain;
  const auto& config = served.config;
  auto& daemon = served.daemon;
  auto& status = served.status;
  ASSERT_TRUE(status.await([](const auto&) { return true; }, 20s)) << daemon->output();

  ImuWriter imu(served.participant, config);
  ASSERT_TRUE(imu.wait_for_daemon()) << daemon->output();
  stream(imu, "imu-01", 0, 1'000'000'000, 10);
  ASSERT_TRUE(status.await(
      [](const auto& s) { return sensor(s, "imu-01") != nullptr && sensor(s, "imu-01")->accepted() == 10; },
      15s))
      << describe(status.last()) << daemon->output();

  RawWriter raw(domain, config, dds::kImuTopic, "mocap::ImuSample", config.topics.imu);
  ASSERT_TRUE(raw.wait_for_readers(1)) << daemon->output();
  mocap::ImuSample sample;
  sample.sensor_id("imu-01");
  sample.seq(10);
  auto cut = serialized<mocap::ImuSamplePubSubType>(sample);
  cut.resize(4 + 4 + 8 + 4);  // encapsulation, the id's length and "imu-01\0" + padding, seq
  ASSERT_TRUE(raw.send(cut));
  ASSERT_TRUE(raw.send(foreign_encapsulation()));
  const auto counted = status.await([](const auto& s) { return s.invalid_samples() == 2; }, 15s);
  ASSERT_TRUE(counted) << describe(status.last()) << daemon->output();
  EXPECT_EQ(sensor(*counted, "imu-01")->accepted(), 10u);

  stream(imu, "imu-01", 10, 1'100'000'000, 10);
  EXPECT_TRUE(status.await([](const auto& s) { return sensor(s, "imu-01")->accepted() == 20; }, 15s))
      << describe(status.last()) << daemon->output();
  EXPECT_TRUE(daemon->running()) << daemon->output();
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
}

/// An ImuBatch of `hub` with `count` samples of sensor `id` at rest, from `first_seq` on at 100 Hz.
mocap::ImuBatch batch_of(const std::string& hub, const std::string& id, std::uint32_t first_seq, int count) {
  mocap::ImuBatch batch;
  batch.hub(hub);
  for (int k = 0; k < count; ++k) {
    const auto seq = first_seq + static_cast<std::uint32_t>(k);
    batch.samples().push_back(at_rest(id, seq, 1'000'000'000 + 10'000'000LL * seq));
  }
  return batch;
}

// mocapd's mocap/imu_batch reader, against a writer without the IDL's bounds (a foreign stack): a batch
// with an id holding a NUL ("imu-01\0junk", which the generated code would cut to imu-01) and batches over
// the bound of 256 samples do not decode as sent: refused whole and counted invalid, sample for sample. The
// hub's next batch and the sensor's samples are taken as before.
TEST(UndecodablePayload, BatchesWithANulInAnIdOrOverTheBoundAreCountedInvalid) {
  without_intraprocess();
  ServedDaemon served(23, "undecodable-batch-test");
  const int domain = served.domain;
  const auto& config = served.config;
  auto& daemon = served.daemon;
  auto& status = served.status;
  ASSERT_TRUE(status.await([](const auto&) { return true; }, 20s)) << daemon->output();

  RawWriter raw(domain, config, dds::kImuBatchTopic, "mocap::ImuBatch", config.topics.imu_batch);
  ASSERT_TRUE(raw.wait_for_readers(1)) << daemon->output();
  ASSERT_TRUE(raw.send(serialized<mocap::ImuBatchPubSubType>(batch_of("hub-1", "imu-01", 0, 10))));
  ASSERT_TRUE(status.await(
      [](const auto& s) { return sensor(s, "imu-01") != nullptr && sensor(s, "imu-01")->accepted() == 10; },
      15s))
      << describe(status.last()) << daemon->output();

  auto with_nul = batch_of("hub-1", "imu-01", 10, 3);
  with_nul.samples()[1].sensor_id("imu-01#junk");
  auto bytes = serialized<mocap::ImuBatchPubSubType>(with_nul);
  const std::string marked = "imu-01#junk";
  const auto at = std::search(bytes.begin(), bytes.end(), marked.begin(), marked.end());
  ASSERT_NE(at, bytes.end());
  at[6] = 0;
  ASSERT_TRUE(raw.send(bytes));
  ASSERT_TRUE(raw.send(serialized<mocap::ImuBatchPubSubType>(batch_of("hub-1", "imu-01", 10, 300))));
  ASSERT_TRUE(raw.send(serialized<mocap::ImuBatchPubSubType>(batch_of("hub-1", "imu-01", 10, 600))));
  const auto counted = status.await([](const auto& s) { return s.invalid_samples() == 3 + 300 + 600; }, 15s);
  ASSERT_TRUE(counted) << describe(status.last()) << daemon->output();
  EXPECT_EQ(sensor(*counted, "imu-01")->accepted(), 10u);
  EXPECT_NE(
      daemon->output().find("ImuBatch of 3 samples refused (sample 1's sensor id holds a NUL at byte 6"),
      std::string::npos)
      << daemon->output();

  ASSERT_TRUE(raw.send(serialized<mocap::ImuBatchPubSubType>(batch_of("hub-1", "imu-01", 10, 256))));
  EXPECT_TRUE(status.await([](const auto& s) { return sensor(s, "imu-01")->accepted() == 266; }, 15s))
      << describe(status.last()) << daemon->output();
  EXPECT_EQ(status.last()->invalid_samples(), 903u);
  EXPECT_TRUE(daemon->running()) << daemon->output();
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
}

// A client's reader (mocap-echo on mocap/v3/status): a status in a foreign encapsulation and one cut short
// are dropped, and the daemon's real status is still shown.
TEST(UndecodablePayload, ClientsDropStatusThatDoesNotDecode) {
  ScratchDir dir;
  const int domain = reliability_domain(22);
  const std::string config_path = write_config(dir.path());
  const auto config = server::load_config(config_path);
  RawWriter raw(domain, config, dds::kStatusTopic, "mocap::ServerStatus", config.topics.status);
  ChildProcess echo(
      {MOCAP_ECHO_EXE, "--config", config_path, "--domain", std::to_string(domain), "--topic", "status"},
      dir.path() / "echo.log");
  ASSERT_TRUE(raw.wait_for_readers(1)) << echo.output();
  mocap::ServerStatus forged;
  forged.server("forged");
  auto cut = serialized<mocap::ServerStatusPubSubType>(forged);
  cut.resize(20);  // encapsulation, "forged": no counters
  ASSERT_TRUE(raw.send(foreign_encapsulation()));
  ASSERT_TRUE(raw.send(cut));

  auto daemon = start_mocapd(dir.path(), config_path, domain, dir.path() / "calibration.yaml");
  ASSERT_TRUE(
      wait_until([&] { return echo.output().find("status " + kServer + " ") != std::string::npos; }, 20s))
      << echo.output() << daemon->output();
  EXPECT_EQ(echo.output().find("forged"), std::string::npos) << echo.output();
  EXPECT_TRUE(echo.running()) << echo.output();
  echo.signal(SIGTERM);
  EXPECT_EQ(echo.wait(10s), 0) << echo.output();
  daemon->signal(SIGTERM);
  EXPECT_EQ(daemon->wait(15s), 0) << daemon->output();
}

}  // namespace
}  // namespace mocap::test
