// SPDX-License-Identifier: MIT
#include "mocap/server/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mocap::server {
namespace {

const std::filesystem::path kFixtures = std::filesystem::path(MOCAP_TEST_DATA_DIR) / "config";
const std::filesystem::path kExamples = MOCAP_CONFIG_DIR;

std::vector<ConfigError> errors_of(const std::filesystem::path& file) {
  try {
    load_config(file);
  } catch (const ConfigErrors& e) {
    return e.errors();
  }
  return {};
}

struct Expected {
  const char* file;
  int line;
  const char* key;
  const char* message_part;
};

class BrokenConfig : public ::testing::TestWithParam<Expected> {};

TEST_P(BrokenConfig, NamesFileLineAndKey) {
  const Expected& want = GetParam();
  const auto path = kFixtures / want.file;
  const auto errors = errors_of(path);
  ASSERT_FALSE(errors.empty()) << want.file << " loaded without error";
  bool found = false;
  for (const auto& e : errors) {
    if (e.line == want.line && e.key == want.key && e.message.find(want.message_part) != std::string::npos) {
      found = true;
      EXPECT_EQ(e.file, path.string());
      EXPECT_EQ(e.text(),
                path.string() + ":" + std::to_string(want.line) + ": " + want.key + ": " + e.message);
    }
  }
  std::string all;
  for (const auto& e : errors) all += e.text() + "\n";
  EXPECT_TRUE(found) << "expected line " << want.line << " key " << want.key << " got:\n" << all;
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BrokenConfig,
    ::testing::Values(Expected{"unknown_parent.yaml", 6, "skeleton.segments[1].parent", "unknown parent"},
                      Expected{"parent_cycle.yaml", 8, "skeleton.segments[1].parent", "cycle"},
                      Expected{"parent_cycle.yaml", 11, "skeleton.segments[2].parent", "cycle"},
                      Expected{"duplicate_sensor.yaml", 7, "skeleton.segments[2].sensor", "already used"},
                      Expected{"unknown_filter_type.yaml", 4, "filter.type", "kalman9000"},
                      Expected{"negative_noise.yaml", 9, "skeleton.segments[0].filter.gyro_noise", ""},
                      Expected{"missing_sensor.yaml", 6, "skeleton.segments[1].sensor", "missing"},
                      Expected{"unknown_key.yaml", 4, "topics.imu.reliabilty", "unknown key"},
                      Expected{"bad_value.yaml", 4, "dds.domain", "not an integer"},
                      Expected{"unknown_filter_param.yaml", 5, "filter.gyro_nois", "unknown parameter"},
                      Expected{"bad_addresses.yaml", 6, "dds.udp.interfaces", "'localhost' is not an IPv4"},
                      Expected{"bad_addresses.yaml", 7, "dds.discovery_server.address", "10.0.0.300"},
                      Expected{"bad_addresses.yaml", 7, "dds.discovery_server.guid_prefix", "12 hex bytes"},
                      Expected{"many_errors.yaml", 4, "dds.transport", "carrier_pigeon"},
                      Expected{"many_errors.yaml", 6, "ingest.gyro_max", "> 0"},
                      Expected{"many_errors.yaml", 9, "skeleton.segments[0].length", ">= 0"},
                      Expected{"many_errors.yaml", 10, "skeleton.segments[1].name", "duplicate segment"}),
    [](const auto& param_info) {
      std::string name = std::string(param_info.param.file) + "_" + std::to_string(param_info.param.line) +
                         "_" + param_info.param.key;
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(ConfigSyntax, MalformedYamlNamesFileAndLine) {
  const auto path = kFixtures / "syntax_error.yaml";
  const auto errors = errors_of(path);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].file, path.string());
  EXPECT_GE(errors[0].line, 3);
  EXPECT_NE(errors[0].message.find("YAML syntax"), std::string::npos) << errors[0].text();
}

TEST(ConfigErrorsCollected, ManyErrorsAllReported) {
  EXPECT_EQ(errors_of(kFixtures / "many_errors.yaml").size(), 4u);
}

TEST(ConfigErrorsCollected, MissingFileIsAnErrorNotAnExit) {
  const auto errors = errors_of(kFixtures / "no_such_file.yaml");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].message.find("cannot open"), std::string::npos);
}

TEST(ExampleConfigs, AllLoad) {
  for (const char* name : {"full_body.yaml", "upper_body.yaml", "single_sensor.yaml", "broad_replay.yaml"}) {
    SCOPED_TRACE(name);
    ServerConfig c;
    ASSERT_NO_THROW(c = load_config(kExamples / name));
    EXPECT_FALSE(c.skeleton.segments.empty());
  }
  EXPECT_EQ(load_config(kExamples / "full_body.yaml").skeleton.segments.size(), 17u);
}

TEST(ConfigValues, OverridesAndDefaults) {
  const auto c = load_config_text(R"(
dds: { domain: 7, transport: udp, udp: { interfaces: [127.0.0.1], initial_peers: [127.0.0.2] } }
topics:
  imu: { reliability: reliable, history: keep_all, depth: 300 }
filter: { type: two_stage_ekf, gyro_noise: 0.02 }
skeleton:
  segments:
    - { name: b, sensor: s2, parent: a, filter: { type: madgwick } }
    - { name: a, sensor: s1, filter: { k_a: 3.0 } }
)",
                                  "inline");
  EXPECT_EQ(c.domain, 7);
  EXPECT_EQ(c.transport.kind, dds::TransportKind::kUdp);
  EXPECT_EQ(c.transport.initial_peers, std::vector<std::string>{"127.0.0.2"});
  EXPECT_EQ(c.topics.imu.reliability, dds::Reliability::kReliable);
  EXPECT_EQ(c.topics.imu.history, dds::History::kKeepAll);
  EXPECT_EQ(c.topics.imu.depth, 300);
  EXPECT_EQ(c.topics.imu.max_instances, 256);  // default kept
  EXPECT_EQ(c.topics.status.durability, dds::Durability::kTransientLocal);
  ASSERT_EQ(c.skeleton.segments.size(), 2u);
  // parents first
  EXPECT_EQ(c.skeleton.segments[0].name, "a");
  EXPECT_EQ(c.skeleton.segments[1].name, "b");
  const auto& a = std::get<filters::TwoStageEkfParams>(c.skeleton.segments[0].filter);
  EXPECT_DOUBLE_EQ(a.gyro_noise, 0.02);  // inherited from the top-level filter
  EXPECT_DOUBLE_EQ(a.k_a, 3.0);
  EXPECT_TRUE(std::holds_alternative<filters::MadgwickParams>(c.skeleton.segments[1].filter));
}

TEST(ConfigPrint, OneLinePerKey) {
  const auto c = load_config(kExamples / "broad_replay.yaml");
  const auto lines = describe_config(c);
  auto has = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  EXPECT_TRUE(has("dds.transport = shm"));
  EXPECT_TRUE(has("topics.imu.history = keep_all"));
  EXPECT_TRUE(has("filter.type = robust_two_stage_ekf"));
  EXPECT_TRUE(has("skeleton.segments.imu.sensor = broad"));
}

}  // namespace
}  // namespace mocap::server
