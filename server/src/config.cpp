// SPDX-License-Identifier: MIT
#include "mocap/server/config.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numbers>
#include <optional>
#include <string_view>
#include <utility>

#include "config/config_keys.hpp"
#include "config/config_loader.hpp"
#include "config/scalar_text.hpp"
#include "config/yaml_reader.hpp"
#include "mocap/filters/euler.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/server/ros2_names.hpp"
#include "mocap/server/security_files.hpp"
#include "mocap/text/names.hpp"

namespace mocap::server {

std::string ConfigError::text() const {
  std::string out = line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

namespace {

std::string join_errors(const std::vector<ConfigError>& errors) {
  std::string out;
  for (const auto& e : errors) out += (out.empty() ? "" : "\n") + e.text();
  return out;
}

}  // namespace

ConfigErrors::ConfigErrors(std::vector<ConfigError> errors)
    : std::runtime_error(join_errors(errors)), errors_(std::move(errors)) {}

namespace {

/// The filter of a configuration without filter.type: the project's default, as in mocap-eval.
constexpr std::string_view kDefaultFilter = filters::kFilterNames[0];

constexpr Choice<dds::TransportKind> kTransports[] = {
    {"discovery_server", dds::TransportKind::kDiscoveryServer},
    {"shm", dds::TransportKind::kShm},
    {"udp", dds::TransportKind::kUdp}};
constexpr Choice<dds::Reliability> kReliabilities[] = {{"best_effort", dds::Reliability::kBestEffort},
                                                       {"reliable", dds::Reliability::kReliable}};
constexpr Choice<dds::History> kHistories[] = {{"keep_last", dds::History::kKeepLast},
                                               {"keep_all", dds::History::kKeepAll}};
constexpr Choice<dds::Durability> kDurabilities[] = {{"volatile", dds::Durability::kVolatile},
                                                     {"transient_local", dds::Durability::kTransientLocal}};

}  // namespace

ServerConfig ConfigLoader::load() {
  ServerConfig config;
  config.source = reader_->source();
  if (reader_->has_errors()) return config;  // the document could not be read at all
  const YAML::Node& root = reader_->root();
  if (!root || root.IsNull()) {
    reader_->error_at_line(1, "", "empty configuration");
    return config;
  }
  const auto top = reader_->map(root, "",
                                {"server", "dds", "topics", "ingest", "earth_frame", "filter", "skeleton",
                                 "calibration", "actors", "security", "ros2"});
  if (!top) return config;
  if (const auto m = top->map("server", section_keys(server_keys(), "server"))) {
    load_server(*m, config);
  }
  if (const auto m = top->map("dds", {"domain", "transport", "udp", "discovery_server", "partition",
                                      "ownership_strength", "liveliness_lease_s"})) {
    load_dds(*m, config);
  }
  if (const auto m = top->map("topics", {"imu", "imu_batch", "segment", "segments", "skeleton", "status",
                                         "command", "ros2_imu"})) {
    load_topics(*m, config.topics);
  }
  // The outputs a standby duplicates; status stays SHARED (each daemon's own, keyed by server.name),
  // and so do the inputs and commands, which every daemon of a pair must receive.
  for (dds::QosSpec* output : {&config.topics.segment, &config.topics.segments, &config.topics.skeleton}) {
    output->ownership_strength = config.ownership_strength;
    output->liveliness_lease_s = config.liveliness_lease_s;
  }
  if (const auto m = top->map("ingest", section_keys(ingest_keys(), "ingest")))
    load_ingest(*m, config.ingest);
  if (const YAML::Node* e = top->find("earth_frame")) {
    if (auto text = reader_->text(*e, "earth_frame")) earth_frame_ = {*text, *e};
  }
  config.filter = load_filter(top->find("filter"), "filter", std::nullopt);
  load_actors(*top, config);
  // One actor: its ingest thread filters (a worker would only add a hand-off). Several: two workers, as
  // many as the cores mocapd is sized for (docs/daemon.md, "Threads").
  if (!workers_given_) {
    config.workers =
        config.actors.size() > 1 ? static_cast<int>(std::min<std::size_t>(config.actors.size(), 2)) : 0;
  }
  if (const auto m = top->map("security")) load_security(*m, config);
  if (const auto m = top->map("ros2", {"imu", "magnetic_field"})) load_ros2(*m, config);
  return config;
}

void ConfigLoader::load_server(const YamlMap& m, ServerConfig& c) {
  for (const auto& key : server_keys()) {
    if (key.name.starts_with("server.") && read_key(m, key, c) && key.name == "server.workers") {
      workers_given_ = true;
    }
  }
}

void ConfigLoader::load_dds(const YamlMap& m, ServerConfig& c) {
  read_key(m, config_key(server_keys(), "dds.domain"), c);
  m.read("transport", c.transport.kind, kTransports);
  if (std::string partition; m.read("partition", partition)) {
    if (const auto problem = text::partition_problem(partition)) {
      m.error("partition", quote_for_error(partition) + ": " + *problem);
    } else {
      c.transport.partition = partition;
    }
  }
  // DDS strengths are unsigned 32-bit; mocapd keeps them to the signed range that every DDS reads alike.
  if (int strength = 0; m.read("ownership_strength", strength, IntRange{0, 2'147'483'647})) {
    c.ownership_strength = strength;
  }
  read_key(m, config_key(server_keys(), "dds.liveliness_lease_s"), c);
  if (c.ownership_strength && c.liveliness_lease_s == 0.0) {
    m.error("ownership_strength",
            "needs dds.liveliness_lease_s: without a lease, readers leave a dead primary only when its "
            "participant's lease (20 s) ends");
  }
  if (const auto udp = m.map("udp", {"interfaces", "initial_peers"})) {
    udp->read_ipv4_list("interfaces", c.transport.interfaces);
    udp->read_ipv4_list("initial_peers", c.transport.initial_peers);
  }
  if (const auto ds = m.map("discovery_server", {"address", "port", "guid_prefix"})) {
    ds->read_ipv4("address", c.transport.server_address);
    ds->read("port", c.transport.server_port, IntRange{1, 65535});
    std::string prefix;
    if (ds->read("guid_prefix", prefix)) {
      if (is_guid_prefix(prefix)) {
        c.transport.server_guid_prefix = prefix;
      } else {
        ds->error("guid_prefix", "expected 12 hex bytes separated by dots");
      }
    }
  }
}

void ConfigLoader::load_security(const YamlMap& m, ServerConfig& c) {
  std::string known;
  for (const auto& file : kSecurityFiles) known += (known.empty() ? "" : ", ") + std::string(file.key);
  for (const auto& entry : m.entries()) {
    const bool is_file = std::any_of(std::begin(kSecurityFiles), std::end(kSecurityFiles),
                                     [&](const SecurityFile& file) { return entry.key == file.key; });
    if (!is_file) reader_->error(entry.key_node, m.path(entry.key), "unknown key (known: " + known + ")");
  }
  const std::filesystem::path base = std::filesystem::path(c.source).parent_path();
  dds::SecuritySpec security;
  security.enabled = true;
  bool complete = true;
  for (const auto& file : kSecurityFiles) {
    std::string path;
    if (m.find(file.key) == nullptr) {
      m.error(file.key, "missing: security needs all of " + known);
    } else if (m.read(file.key, path) && path.empty()) {
      m.error(file.key, "expected the path of a file");
    }
    if (path.empty()) {
      complete = false;  // reported
      continue;
    }
    security.*file.field = std::filesystem::absolute(base / path).lexically_normal().string();
  }
  if (!complete) return;
  for (const auto& problem : check_security_files(security)) m.error(problem.key, problem.message);
  c.transport.security = security;
}

void ConfigLoader::load_qos(const YamlMap& topics, const char* topic, dds::QosSpec& q) {
  const auto m = topics.map(topic, {"reliability", "history", "depth", "durability", "heartbeat_ms",
                                    "max_blocking_ms", "max_instances"});
  if (!m) return;
  m->read("reliability", q.reliability, kReliabilities);
  m->read("history", q.history, kHistories);
  m->read("durability", q.durability, kDurabilities);
  m->read("depth", q.depth, IntRange{1, 10'000});
  m->read("heartbeat_ms", q.heartbeat_ms, IntRange{1, 60'000});
  m->read("max_blocking_ms", q.max_blocking_ms, IntRange{0, 60'000});
  m->read("max_instances", q.max_instances, IntRange{1, 100'000});
}

void ConfigLoader::load_topics(const YamlMap& m, TopicsConfig& t) {
  load_qos(m, "imu", t.imu);
  t.imu_batch = t.imu;  // what imu_batch does not set is imu's
  load_qos(m, "imu_batch", t.imu_batch);
  load_qos(m, "segment", t.segment);
  load_qos(m, "segments", t.segments);
  load_qos(m, "skeleton", t.skeleton);
  load_qos(m, "status", t.status);
  load_qos(m, "command", t.command);
  load_qos(m, "ros2_imu", t.ros2_imu);
}

void ConfigLoader::load_ros2(const YamlMap& m, ServerConfig& c) {
  std::map<std::string, std::string> sensors;  // configured sensor id -> segment
  for (const auto& actor : c.actors) {
    for (const auto& seg : actor.skeleton.segments) sensors.emplace(seg.sensor, seg.name);
  }
  const auto read_topics = [&](const char* key, std::map<std::string, std::string>& out) {
    const auto topics = m.map(key);
    if (!topics) return;
    std::map<std::string, std::string> by_sensor;
    for (const auto& entry : topics->entries()) {
      const std::string path = topics->path(entry.key);
      bool ok = true;
      if (const auto problem = ros2_topic_problem(entry.key)) {
        reader_->error(entry.key_node, path, quote_for_error(entry.key) + ": " + *problem);
        ok = false;
      }
      std::string sensor;
      if (!topics->read_name(entry.key, sensor)) continue;
      if (!sensors.contains(sensor)) {
        topics->error(entry.key, "unknown sensor " + quote_for_error(sensor) + ": no segment has it");
        ok = false;
      } else if (auto [it, fresh] = by_sensor.emplace(sensor, entry.key); !fresh) {
        topics->error(entry.key, "sensor " + quote_for_error(sensor) + " already has topic " +
                                     quote_for_error(it->second));
        ok = false;
      }
      if (ok) out[entry.key] = sensor;
    }
  };
  read_topics("imu", c.ros2.imu);
  read_topics("magnetic_field", c.ros2.magnetic_field);
  const auto topics = m.map("magnetic_field");
  for (const auto& [topic, sensor] : c.ros2.magnetic_field) {
    // A named capture: clang 14 cannot capture a structured binding.
    const bool has_imu = std::any_of(c.ros2.imu.begin(), c.ros2.imu.end(),
                                     [&id = sensor](const auto& imu) { return imu.second == id; });
    if (!has_imu && topics) {
      topics->error(topic, "sensor " + quote_for_error(sensor) +
                               " has no ros2.imu topic: a magnetic field is paired with its Imu samples");
    }
  }
}

void ConfigLoader::load_ingest(const YamlMap& m, IngestConfig& in) {
  for (const auto& key : ingest_keys()) read_key(m, key, in);
}

filters::FilterParams ConfigLoader::load_filter(const YAML::Node* node, const std::string& path,
                                                const std::optional<filters::FilterParams>& base) {
  filters::FilterParams params = base.value_or(*filters::default_params(kDefaultFilter));
  std::optional<YamlMap> m;
  if (node != nullptr && !node->IsNull()) {
    m = reader_->map(*node, path);
    if (!m) return params;
  }
  bool fresh = !base.has_value();
  if (std::string type; m && m->read("type", type)) {
    if (auto p = filters::default_params(type)) {
      fresh = fresh || filters::filter_name(*p) != filters::filter_name(params);
      if (fresh) params = *p;
    } else {
      m->error("type", "unknown filter type " + quote_for_error(type) +
                           " (known: " + filters::filter_names_list() + ")");
    }
  }
  if (fresh && earth_frame_) {
    if (auto e = filters::set_param(params, "earth_frame", earth_frame_->first)) {
      reader_->error(earth_frame_->second, "earth_frame", *e);
    }
  }
  if (!m) return params;
  for (const auto& entry : m->entries()) {
    if (entry.key == "type") continue;
    if (const auto text = reader_->text(entry.value, m->path(entry.key))) {
      if (auto e = filters::set_param(params, entry.key, *text))
        reader_->error(entry.key_node, m->path(entry.key), *e);
    }
  }
  for (const auto& pe : filters::validate(params)) m->error(pe.field, pe.message);
  return params;
}

std::filesystem::path calibration_path(const ServerConfig& config, const ActorConfig& actor) {
  // The loader made a relative calibration.file relative to its file; one set in code is the process's.
  if (const std::string& file = actor.calibration.file; !file.empty()) return file;
  std::filesystem::path dir;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state != nullptr && *state != '\0') {
    dir = state;
  } else if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    dir = std::filesystem::path(home) / ".local" / "state";
  } else {
    dir = std::filesystem::temp_directory_path();
  }
  const std::string own = config.actors.size() > 1 ? "." + actor.skeleton.name : "";
  return dir / "mocapd" / (config.name + own + ".calibration.yaml");
}

const ActorConfig* find_actor(const ServerConfig& config, std::string_view name, std::string& error) {
  if (name.empty() && config.actors.size() == 1) return &config.actors.front();
  for (const auto& actor : config.actors) {
    if (actor.skeleton.name == name) return &actor;
  }
  std::string names;
  for (const auto& actor : config.actors) names += (names.empty() ? "" : ", ") + actor.skeleton.name;
  error = name.empty() ? config.source + " has " + std::to_string(config.actors.size()) +
                             " actors: name one (" + names + ")"
                       : config.source + " has no actor " + quote_for_error(name) + " (it has " + names + ")";
  return nullptr;
}

ServerConfig load_config(const std::filesystem::path& path) {
  return *read_document(
      path.string(), [&] { return YamlReader::from_file(path); },
      [](YamlReader& r) { return ConfigLoader(r).load(); });
}

ServerConfig load_config_text(const std::string& text, const std::string& source) {
  return *read_document(
      source, [&] { return YamlReader(text, source); }, [](YamlReader& r) { return ConfigLoader(r).load(); });
}

}  // namespace mocap::server
