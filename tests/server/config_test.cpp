// SPDX-License-Identifier: MIT
#include "mocap/server/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "config_errors.hpp"
#include "scratch_directory.hpp"

namespace mocap::server {
namespace {

using test::has_error;
using namespace std::string_literals;

const std::filesystem::path kFixtures = std::filesystem::path(MOCAP_TEST_DATA_DIR) / "config";
const std::filesystem::path kExamples = MOCAP_CONFIG_DIR;

std::vector<ConfigError> errors_of(const std::filesystem::path& file) {
  return test::errors_of([&] { load_config(file); });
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
  EXPECT_TRUE(has_error(errors_of(path), path.string(), want.line, want.key, want.message_part));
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
  for (const char* name :
       {"full_body.yaml", "upper_body.yaml", "single_sensor.yaml", "broad_replay.yaml", "feet_only.yaml"}) {
    SCOPED_TRACE(name);
    ServerConfig c;
    ASSERT_NO_THROW(c = load_config(kExamples / name));
    EXPECT_FALSE(c.actors.front().skeleton.segments.empty());
  }
  EXPECT_EQ(load_config(kExamples / "full_body.yaml").actors.front().skeleton.segments.size(), 17u);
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
  ASSERT_EQ(c.actors.front().skeleton.segments.size(), 2u);
  // parents first
  EXPECT_EQ(c.actors.front().skeleton.segments[0].name, "a");
  EXPECT_EQ(c.actors.front().skeleton.segments[1].name, "b");
  const auto& a = std::get<filters::TwoStageEkfParams>(c.actors.front().skeleton.segments[0].filter);
  EXPECT_DOUBLE_EQ(a.gyro_noise, 0.02);  // inherited from the top-level filter
  EXPECT_DOUBLE_EQ(a.k_a, 3.0);
  EXPECT_TRUE(std::holds_alternative<filters::MadgwickParams>(c.actors.front().skeleton.segments[1].filter));
}

TEST(ConfigValues, PartitionAndHotStandby) {
  const auto c = load_config_text(
      "dds: { partition: studio-a, ownership_strength: 200, liveliness_lease_s: 0.15 }\n" + std::string(R"(
skeleton:
  segments:
    - { name: pelvis, sensor: imu-01 }
)"),
      "standby.yaml");
  EXPECT_EQ(c.transport.partition, "studio-a");
  EXPECT_EQ(c.ownership_strength, 200);
  EXPECT_EQ(c.topics.segment.ownership_strength, 200);
  EXPECT_EQ(c.topics.skeleton.liveliness_lease_s, 0.15);
  EXPECT_FALSE(c.topics.status.ownership_strength);  // each daemon's own status, shared
  EXPECT_FALSE(c.topics.imu.ownership_strength);
  const auto lines = describe_config(c);
  for (const char* line :
       {"dds.partition = studio-a", "dds.ownership_strength = 200", "dds.liveliness_lease_s = 0.15",
        "topics.segment.ownership = exclusive, strength 200", "topics.status.ownership = shared",
        "topics.status.liveliness_lease_s = infinite"}) {
    EXPECT_NE(std::find(lines.begin(), lines.end(), line), lines.end()) << line;
  }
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

// --- Every value has a range, and every shape mistake is an error at its line ---------------------

/// The documented size limit of a configuration file (config/README.md).
constexpr std::size_t kOneMebibyte = std::size_t{1} << 20;

/// A valid skeleton, for cases that break something else.
const std::string kSkeleton = "skeleton:\n  segments:\n    - { name: pelvis, sensor: imu-01 }\n";

struct BadText {
  const char* name;
  std::string text;
  int line;
  const char* key;
  const char* message_part;
};

void PrintTo(const BadText& c, std::ostream* out) { *out << c.name; }

std::vector<ConfigError> errors_of_text(const std::string& text, const std::string& source) {
  return test::errors_of([&] { load_config_text(text, source); });
}

class BadConfigText : public ::testing::TestWithParam<BadText> {};

TEST_P(BadConfigText, NamesLineAndKey) {
  const BadText& want = GetParam();
  const std::string source = std::string(want.name) + ".yaml";
  EXPECT_TRUE(has_error(errors_of_text(want.text, source), source, want.line, want.key, want.message_part));
}

// A list or a mapping where one value belongs (or as a key) is an error at its line: a yaml-cpp exception
// escaping load_config would end mocapd without a word.
INSTANTIATE_TEST_SUITE_P(
    NotOneValue, BadConfigText,
    ::testing::Values(
        BadText{"nested_interface", "dds:\n  udp: { interfaces: [[1, 2]] }\n" + kSkeleton, 2,
                "dds.udp.interfaces", "not a list"},
        BadText{"list_key_at_root", "[a, b]: 1\n" + kSkeleton, 1, "", "a key must be text, not a list"},
        BadText{"mapping_key_in_server", "server:\n  { a: 1 }: x\n" + kSkeleton, 2, "server",
                "not a mapping"},
        BadText{"list_key_in_filter", "filter:\n  [gyro_noise]: 1\n" + kSkeleton, 2, "filter", "not a list"},
        BadText{"list_key_in_poses", kSkeleton + "calibration:\n  poses:\n    [p]: {}\n", 6,
                "calibration.poses", "not a list"},
        BadText{"null_key_in_hinges", kSkeleton + "calibration:\n  hinges:\n    ~: [0, 1, 0]\n", 6,
                "calibration.hinges", "not empty"},
        BadText{"list_as_name", "server:\n  name: [a]\n" + kSkeleton, 2, "server.name",
                "expected text, not a list"},
        BadText{"list_as_earth_frame", "earth_frame: [enu]\n" + kSkeleton, 1, "earth_frame", "not a list"},
        BadText{"list_in_direction",
                "skeleton:\n  segments:\n    - { name: a, sensor: s, direction: [[1], 0, 0] }\n", 3,
                "skeleton.segments[0].direction", "expected a number, not a list"},
        BadText{"list_as_port", "dds:\n  discovery_server: { port: [1] }\n" + kSkeleton, 2,
                "dds.discovery_server.port", "not a list"},
        BadText{"mapping_as_filter_value", "filter:\n  gyro_noise: { a: 1 }\n" + kSkeleton, 2,
                "filter.gyro_noise", "not a mapping"},
        BadText{"list_as_segment", "skeleton:\n  segments:\n    - [a]\n", 3, "skeleton.segments[0]",
                "expected a mapping, not a list"},
        BadText{"mapping_as_segments", "skeleton:\n  segments: { a: 1 }\n", 2, "skeleton.segments",
                "expected a list, not a mapping"},
        // yaml-cpp 0.7 decodes \N to the byte 0x85: a sensor id that no calibration file could hold.
        BadText{"stray_byte_from_escape", "skeleton:\n  segments:\n    - { name: a, sensor: \"imu\\N\" }\n",
                3, "skeleton.segments[0].sensor", "'imu\\x85' is not UTF-8 text"},
        BadText{"duplicate_key", "server:\n  name: a\n  name: b\n" + kSkeleton, 3, "server.name",
                "duplicate key"}),
    [](const ::testing::TestParamInfo<BadText>& p) { return std::string(p.param.name); });

// Names go on the wire, bounded to NAME_LENGTH - 1 bytes of UTF-8 without control characters: a longer
// one would be cut there, and a sensor's id would then never match its samples.
INSTANTIATE_TEST_SUITE_P(
    Names, BadConfigText,
    ::testing::Values(
        BadText{"sensor_id_too_long",
                "skeleton:\n  segments:\n    - { name: a, sensor: " + std::string(64, 's') + " }\n", 3,
                "skeleton.segments[0].sensor", "is not a name: longer than 63 bytes"},
        BadText{"segment_with_tab", "skeleton:\n  segments:\n    - { name: \"a\\tb\", sensor: s }\n", 3,
                "skeleton.segments[0].name", "is not a name: control character"},
        BadText{"empty_server_name", "server: { name: \"\" }\n" + kSkeleton, 1, "server.name",
                "is not a name: empty"},
        BadText{
            "skeleton_name_too_long",
            "skeleton:\n  name: " + std::string(70, 'x') + "\n  segments:\n    - { name: a, sensor: s }\n", 2,
            "skeleton.name", "longer than 63 bytes"}),
    [](const ::testing::TestParamInfo<BadText>& p) { return std::string(p.param.name); });

// Every value has a range: 1e-300 s and .inf Hz would pass a type check, and the first two spin a core.
INSTANTIATE_TEST_SUITE_P(
    OutOfRange, BadConfigText,
    ::testing::Values(
        BadText{"status_period_tiny", "server: { status_period_s: 1e-300 }\n" + kSkeleton, 1,
                "server.status_period_s", "must be >= 0.05 and <= 3600, got '1e-300'"},
        BadText{"skeleton_rate_inf", "server: { skeleton_rate_hz: .inf }\n" + kSkeleton, 1,
                "server.skeleton_rate_hz", "must be >= 1 and <= 1000, got '.inf'"},
        BadText{"stale_after_inf", "server: { stale_after_s: .inf }\n" + kSkeleton, 1, "server.stale_after_s",
                "must be >= 0.01 and <= 3600"},
        BadText{"stale_after_nan", "server: { stale_after_s: .nan }\n" + kSkeleton, 1, "server.stale_after_s",
                "must be >= 0.01 and <= 3600"},
        BadText{"skeleton_rate_overflow", "server: { skeleton_rate_hz: 1e999 }\n" + kSkeleton, 1,
                "server.skeleton_rate_hz", "beyond the range of a double"},
        BadText{"domain_233", "dds: { domain: 233 }\n" + kSkeleton, 1, "dds.domain",
                "must be an integer in 0..232"},
        BadText{"domain_huge", "dds: { domain: 99999999999999999999 }\n" + kSkeleton, 1, "dds.domain",
                "must be an integer in 0..232"},
        BadText{"domain_fraction", "dds: { domain: 1.5 }\n" + kSkeleton, 1, "dds.domain", "not an integer"},
        BadText{"workers_negative", "server:\n  name: a\n  workers: -1\n" + kSkeleton, 3, "server.workers",
                "must be an integer in 0..32"},
        BadText{"workers_above_the_actors_bound", "server: { workers: 33 }\n" + kSkeleton, 1,
                "server.workers", "must be an integer in 0..32"},
        BadText{"workers_fraction", "server: { workers: 1.5 }\n" + kSkeleton, 1, "server.workers",
                "not an integer"},
        BadText{"workers_text", "server:\n  workers: two\n" + kSkeleton, 2, "server.workers", "two"},
        BadText{"partition_wildcard", "dds: { partition: 'studio-*' }\n" + kSkeleton, 1, "dds.partition",
                "wildcard"},
        BadText{"partition_empty", "dds: { partition: '' }\n" + kSkeleton, 1, "dds.partition", "empty"},
        BadText{"strength_negative", "dds: { ownership_strength: -1, liveliness_lease_s: 0.1 }\n" + kSkeleton,
                1, "dds.ownership_strength", "0..2147483647"},
        BadText{"strength_without_lease", "dds: { ownership_strength: 100 }\n" + kSkeleton, 1,
                "dds.ownership_strength", "needs dds.liveliness_lease_s"},
        BadText{"lease_zero", "dds: { liveliness_lease_s: 0 }\n" + kSkeleton, 1, "dds.liveliness_lease_s",
                "must be >= 0.01 and <= 3600"},
        BadText{"port_zero", "dds: { discovery_server: { port: 0 } }\n" + kSkeleton, 1,
                "dds.discovery_server.port", "1..65535"},
        BadText{"port_65536", "dds: { discovery_server: { port: 65536 } }\n" + kSkeleton, 1,
                "dds.discovery_server.port", "1..65535"},
        BadText{"depth_zero", "topics:\n  imu: { depth: 0 }\n" + kSkeleton, 2, "topics.imu.depth",
                "1..10000"},
        BadText{"depth_10001", "topics:\n  command: { depth: 10001 }\n" + kSkeleton, 2,
                "topics.command.depth", "1..10000"},
        BadText{"heartbeat_zero", "topics:\n  segment: { heartbeat_ms: 0 }\n" + kSkeleton, 2,
                "topics.segment.heartbeat_ms", "1..60000"},
        BadText{"max_blocking_negative", "topics:\n  imu: { max_blocking_ms: -1 }\n" + kSkeleton, 2,
                "topics.imu.max_blocking_ms", "0..60000"},
        BadText{"max_instances_100001", "topics:\n  status: { max_instances: 100001 }\n" + kSkeleton, 2,
                "topics.status.max_instances", "1..100000"},
        BadText{"gyro_max_nan", "ingest: { gyro_max: .nan }\n" + kSkeleton, 1, "ingest.gyro_max",
                "must be > 0 and <= 1000"},
        BadText{"accel_max_inf", "ingest: { accel_max: .inf }\n" + kSkeleton, 1, "ingest.accel_max",
                "must be > 0 and <= 10000"},
        BadText{"dt_max_zero", "ingest: { dt_max_s: 0 }\n" + kSkeleton, 1, "ingest.dt_max_s",
                "must be > 0 and <= 60"},
        BadText{"dt_max_61", "ingest: { dt_max_s: 61 }\n" + kSkeleton, 1, "ingest.dt_max_s",
                "must be > 0 and <= 60"},
        BadText{"length_101", "skeleton:\n  segments:\n    - { name: a, sensor: s, length: 101 }\n", 3,
                "skeleton.segments[0].length", "must be >= 0 and <= 100"},
        BadText{"offset_far", "skeleton:\n  segments:\n    - { name: a, sensor: s, offset: [0, 0, 1e9] }\n",
                3, "skeleton.segments[0].offset", "must be >= -100 and <= 100"},
        BadText{"direction_inf",
                "skeleton:\n  segments:\n    - { name: a, sensor: s, direction: [0, .inf, 1] }\n", 3,
                "skeleton.segments[0].direction", "must be a finite number"},
        BadText{"pose_angle",
                kSkeleton + "calibration:\n  poses: { p: { pelvis: [0, 1000, 0] } }\n  pose: p\n", 5,
                "calibration.poses.p.pelvis", "must be >= -360 and <= 360"},
        BadText{"hold_huge", "calibration: { hold_s: 1e9 }\n" + kSkeleton, 1, "calibration.hold_s",
                "must be > 0 and <= 60"},
        BadText{"still_zero", "calibration: { still_deg: 0 }\n" + kSkeleton, 1, "calibration.still_deg",
                "must be > 0 and <= 90"},
        BadText{"bend_181", "calibration: { bend_deg: 181 }\n" + kSkeleton, 1, "calibration.bend_deg",
                "must be > 0 and <= 180"},
        BadText{"timeout_inf", "calibration: { timeout_s: .inf }\n" + kSkeleton, 1, "calibration.timeout_s",
                "must be > 0 and <= 3600"},
        BadText{"timeout_below_hold", "calibration:\n  hold_s: 10\n  timeout_s: 5\n" + kSkeleton, 3,
                "calibration.timeout_s", "longer than hold_s"}),
    [](const ::testing::TestParamInfo<BadText>& p) { return std::string(p.param.name); });

std::string nested_lists(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

/// Pose `p0` maps 2000 segments to angles; poses p1..p200 are aliases of it: 1.6 million nodes to walk
/// (and as many "unknown segment" errors) from 60 kB of text.
std::string aliased_poses() {
  std::string text = kSkeleton + "calibration:\n  poses:\n    p0: &big {";
  for (int i = 0; i < 2000; ++i) text += (i ? ", s" : "s") + std::to_string(i) + ": [0, 0, 0]";
  text += "}\n";
  for (int i = 1; i <= 200; ++i) text += "    p" + std::to_string(i) + ": *big\n";
  return text;
}

/// Nine levels of ten aliases each: a billion nodes for whoever walks the tree.
std::string billion_laughs() {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 9; ++level) {
    const std::string prev = "*l" + std::to_string(level - 1);
    text += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", " : "") + prev;
    text += "]\n";
  }
  return text + kSkeleton;
}

// Whatever the document, load_config_text ends in a ConfigErrors or a configuration, quickly and in
// bounded memory.
INSTANTIATE_TEST_SUITE_P(
    HostileDocument, BadConfigText,
    ::testing::Values(
        BadText{"two_documents", "server: { name: a }\n---\nserver: { name: b }\n" + kSkeleton, 2, "",
                "a second YAML document"},
        BadText{"deep_nesting", "server: " + nested_lists(100) + "\n" + kSkeleton, 1, "",
                "nested deeper than 64"},
        BadText{"recursive_alias", "skeleton: &s\n  segments:\n    - *s\n", 3, "", "contains itself"},
        BadText{"aliased_poses", aliased_poses(), 15, "", "more than 100000 nodes"},
        BadText{"billion_laughs", billion_laughs(), 5, "", "more than 100000 nodes"},
        BadText{"nul_byte", "server: { name: a\0b }\n"s + kSkeleton, 1, "",
                "column 18: control character 0x00"},
        BadText{"latin1_text", "server: { name: caf\xe9 }\n" + kSkeleton, 1, "",
                "column 20: byte 0xe9 is not UTF-8"},
        BadText{"utf16_bom",
                "\xff\xfe"
                "s\0e\0r\0",
                1, "", "column 1: byte 0xff is not UTF-8"},
        BadText{"too_big", "# " + std::string(kOneMebibyte, 'x') + "\n" + kSkeleton, 0, "", "too big"},
        BadText{"empty", "", 1, "", "empty configuration"},
        BadText{"only_a_comment", "# nothing\n", 1, "", "empty configuration"},
        BadText{"null_document", "---\n~\n...\n", 1, "", "empty configuration"},
        BadText{"scalar_document", "hello\n", 1, "", "expected a mapping, not a single value"},
        BadText{"undefined_alias", "server: *nowhere\n" + kSkeleton, 1, "", "YAML syntax"}),
    [](const ::testing::TestParamInfo<BadText>& p) { return std::string(p.param.name); });

// The ros2: inputs (docs/ros2.md): ROS 2 topic names, configured sensors, one topic of each per sensor.
INSTANTIATE_TEST_SUITE_P(
    Ros2Inputs, BadConfigText,
    ::testing::Values(
        BadText{"ros2_topic_without_slash", kSkeleton + "ros2:\n  imu: { imu/data: imu-01 }\n", 5,
                "ros2.imu.imu/data", "expected a ROS 2 topic such as /imu/data"},
        BadText{"ros2_topic_with_dash", kSkeleton + "ros2:\n  imu: { /imu-01/data: imu-01 }\n", 5,
                "ros2.imu./imu-01/data", "has a character other than"},
        BadText{"ros2_unknown_sensor", kSkeleton + "ros2:\n  imu: { /imu/data: imu-99 }\n", 5,
                "ros2.imu./imu/data", "unknown sensor 'imu-99'"},
        BadText{"ros2_two_topics_one_sensor", kSkeleton + "ros2:\n  imu: { /a: imu-01, /b: imu-01 }\n", 5,
                "ros2.imu./b", "already has topic '/a'"},
        BadText{"ros2_field_without_imu", kSkeleton + "ros2:\n  magnetic_field: { /imu/mag: imu-01 }\n", 5,
                "ros2.magnetic_field./imu/mag", "has no ros2.imu topic"},
        BadText{"ros2_unknown_key", kSkeleton + "ros2:\n  gps: {}\n", 5, "ros2.gps", "unknown key"},
        BadText{"ros2_imu_qos", kSkeleton + "topics:\n  ros2_imu: { depth: 0 }\n", 5, "topics.ros2_imu.depth",
                "must be an integer in 1..10000"}),
    [](const ::testing::TestParamInfo<BadText>& p) { return std::string(p.param.name); });

TEST(ConfigValues, Ros2InputsMapTopicsToSensors) {
  const auto config = load_config_text(kSkeleton +
                                           "ros2:\n  imu: { /imu/data: imu-01 }\n"
                                           "  magnetic_field: { /imu/mag: imu-01 }\n",
                                       "ros2.yaml");
  EXPECT_EQ(config.ros2.imu, (std::map<std::string, std::string>{{"/imu/data", "imu-01"}}));
  EXPECT_EQ(config.ros2.magnetic_field, (std::map<std::string, std::string>{{"/imu/mag", "imu-01"}}));
  // Best effort by default: a reader that matches every ROS 2 writer.
  EXPECT_EQ(config.topics.ros2_imu.reliability, dds::Reliability::kBestEffort);
  EXPECT_EQ(config.topics.ros2_imu.depth, 10);
  const auto lines = describe_config(config);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "ros2.imu./imu/data = imu-01"), lines.end());
}

TEST(ConfigRanges, BoundsAreAccepted) {
  const auto low =
      load_config_text(R"(server: { skeleton_rate_hz: 1, status_period_s: 0.05, stale_after_s: 0.01 }
dds: { domain: 0, discovery_server: { port: 1 } }
topics: { imu: { depth: 1, heartbeat_ms: 1, max_blocking_ms: 0, max_instances: 1 } }
ingest: { gyro_max: 1e-3, accel_max: 1e-3, dt_max_s: 1e-3 }
calibration: { hold_s: 1e-3, still_deg: 1e-3, bend_deg: 1e-3, timeout_s: 0.01 }
)" + kSkeleton,
                       "low.yaml");
  EXPECT_EQ(low.skeleton_rate_hz, 1.0);
  EXPECT_EQ(low.status_period_s, 0.05);
  EXPECT_EQ(low.stale_after_s, 0.01);
  EXPECT_EQ(low.topics.imu.max_blocking_ms, 0);
  EXPECT_EQ(low.transport.server_port, 1);
  const auto high =
      load_config_text(R"(server: { skeleton_rate_hz: 1000, status_period_s: 3600, stale_after_s: 3600 }
dds: { domain: 232, discovery_server: { port: 65535 } }
topics: { imu: { depth: 10000, heartbeat_ms: 60000, max_blocking_ms: 60000, max_instances: 100000 } }
ingest: { gyro_max: 1000, accel_max: 10000, dt_max_s: 60 }
calibration: { hold_s: 60, still_deg: 90, bend_deg: 180, timeout_s: 3600 }
skeleton:
  segments:
    - { name: a, sensor: s, length: 100, offset: [-100, 100, 0] }
)",
                       "high.yaml");
  EXPECT_EQ(high.domain, 232);
  EXPECT_EQ(high.topics.imu.depth, 10000);
  EXPECT_EQ(high.topics.imu.max_instances, 100000);
  EXPECT_EQ(high.ingest.accel_max, 10000.0);
  EXPECT_EQ(high.actors.front().calibration.timeout_s, 3600.0);
  EXPECT_EQ(high.actors.front().skeleton.segments[0].length, 100.0);
}

// Tags, anchors and aliases that stay in bounds, quoted numbers and YAML's other spellings are plain
// YAML: they load.
TEST(ConfigRanges, OrdinaryYamlFeaturesLoad) {
  const auto c = load_config_text(
      R"(server: !!map { name: !!str mocapd, skeleton_rate_hz: "30", status_period_s: +2.5e-1 }
filter: &f { type: madgwick, beta: 0.1 }
skeleton:
  segments:
    - { name: a, sensor: s1, filter: *f }
    - { name: b, sensor: s2, parent: a, filter: *f }
)",
      "features.yaml");
  EXPECT_EQ(c.skeleton_rate_hz, 30.0);
  EXPECT_EQ(c.status_period_s, 0.25);
  EXPECT_TRUE(std::holds_alternative<filters::MadgwickParams>(c.actors.front().skeleton.segments[1].filter));
}

using ConfigFile = test::ScratchDirectoryTest;

TEST_F(ConfigFile, DirectoryIsAnError) {
  const auto errors = errors_of(dir_);
  EXPECT_TRUE(has_error(errors, dir_.string(), 0, "", "is a directory")) << errors.size();
}

TEST_F(ConfigFile, FileAboveOneMebibyteIsAnError) {
  const auto path = dir_ / "big.yaml";
  std::ofstream(path) << kSkeleton << "# " << std::string(kOneMebibyte, 'x') << "\n";
  EXPECT_TRUE(has_error(errors_of(path), path.string(), 0, "", "too big"));
}

}  // namespace
}  // namespace mocap::server
