// SPDX-License-Identifier: MIT
#include "mocap/server/config.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <numbers>
#include <optional>
#include <string_view>
#include <utility>

#include "mocap/filters/euler.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/server/ros2_names.hpp"
#include "mocap/server/security_files.hpp"
#include "mocap/server/yaml_reader.hpp"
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

constexpr Choice<std::string_view> kLogLevels[] = {
    {"trace", "trace"}, {"debug", "debug"},       {"info", "info"}, {"warn", "warn"},
    {"error", "error"}, {"critical", "critical"}, {"off", "off"}};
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

/// Twelve hex bytes separated by dots, as fast-discovery-server prints its GUID prefix.
bool is_guid_prefix(std::string_view text) {
  if (text.size() != 12 * 3 - 1) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool ok = i % 3 == 2 ? text[i] == '.' : std::isxdigit(static_cast<unsigned char>(text[i])) != 0;
    if (!ok) return false;
  }
  return true;
}

/// mocapd's keys, their ranges (config/README.md) and the defaults that depend on other keys; the
/// YamlReader does the YAML and collects the errors.
class Loader {
 public:
  explicit Loader(YamlReader& reader) : reader_(&reader) {}

  ServerConfig load() {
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
    if (const auto m = top->map("server", {"name", "log_level", "skeleton_rate_hz", "status_period_s",
                                           "stale_after_s", "workers"})) {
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
    if (const auto m = top->map("ingest", {"gyro_max", "accel_max", "dt_max_s"}))
      load_ingest(*m, config.ingest);
    if (const YAML::Node* e = top->find("earth_frame")) {
      if (auto text = reader_->text(*e, "earth_frame")) earth_frame_ = {*text, *e};
    }
    config.filter = load_filter(top->find("filter"), "filter", std::nullopt);
    load_actors(*top, config);
    // One actor: its ingest thread filters (a worker would only add a hand-off). Several: two workers, as
    // many as the cores mocapd is sized for (docs/daemon.md, "Threads").
    config.workers = workers_.value_or(
        config.actors.size() > 1 ? static_cast<int>(std::min<std::size_t>(config.actors.size(), 2)) : 0);
    if (const auto m = top->map("security")) load_security(*m, config);
    if (const auto m = top->map("ros2", {"imu", "magnetic_field"})) load_ros2(*m, config);
    return config;
  }

 private:
  void load_server(const YamlMap& m, ServerConfig& c) {
    m.read_name("name", c.name);
    std::string_view level = c.log_level;
    if (m.read("log_level", level, kLogLevels)) c.log_level = level;
    // A faster loop only spins a core: 1000 Hz is above any display and any IMU rate mocapd is fed.
    m.read("skeleton_rate_hz", c.skeleton_rate_hz, Range::closed(1, 1000));
    m.read("status_period_s", c.status_period_s, Range::closed(0.05, 3600));
    m.read("stale_after_s", c.stale_after_s, Range::closed(0.01, 3600));
    // More workers than actors would own nothing; kMaxActors bounds the actors.
    if (int workers = 0; m.read("workers", workers, IntRange{0, static_cast<int>(kMaxActors)})) {
      workers_ = workers;
    }
  }

  static void load_dds(const YamlMap& m, ServerConfig& c) {
    m.read("domain", c.domain, IntRange{0, 232});  // the largest domain id whose UDP ports fit in 16 bits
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
    m.read("liveliness_lease_s", c.liveliness_lease_s, Range::closed(0.01, 3600));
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

  /// DDS-Security: all six files or none (docs/security.md), each relative to this file's directory and
  /// checked now, so that a wrong one is reported here and not by Fast DDS when mocapd starts.
  void load_security(const YamlMap& m, ServerConfig& c) {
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

  static void load_qos(const YamlMap& topics, const char* topic, dds::QosSpec& q) {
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

  static void load_topics(const YamlMap& m, TopicsConfig& t) {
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

  /// ros2.imu and ros2.magnetic_field: ROS 2 topic -> a configured sensor, at most one topic of each per
  /// sensor; a magnetometer only for a sensor that has an Imu topic (its samples are paired with them).
  void load_ros2(const YamlMap& m, ServerConfig& c) {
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

  static void load_ingest(const YamlMap& m, IngestConfig& in) {
    m.read("gyro_max", in.gyro_max, Range::above(0, 1000));
    m.read("accel_max", in.accel_max, Range::above(0, 10'000));
    m.read("dt_max_s", in.dt_max_s, Range::above(0, 60));
  }

  /// The params of a `filter:` mapping: `base` (the top-level filter) unless it names another type,
  /// then the global earth_frame, then every key, each by its C++ field name.
  filters::FilterParams load_filter(const YAML::Node* node, const std::string& path,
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

  /// One actor: `skeleton` and `calibration` of `m` (the document, an item of `actors:` or an included
  /// file), whose keys are at `prefix`.
  void load_actor(const YamlMap& m, const std::string& prefix, const filters::FilterParams& filter,
                  ActorConfig& actor) {
    load_skeleton(m, prefix, filter, actor.skeleton);
    if (const auto cal = m.map("calibration", {"file", "pose", "hold_s", "still_deg", "bend_deg", "timeout_s",
                                               "poses", "hinges"})) {
      load_calibration(*cal, actor);
    }
  }

  /// `actors:`, a list whose items are an actor (skeleton, calibration) or `include: FILE` (an actor's
  /// file, relative to this one); without it, the document's own skeleton and calibration are the one actor.
  void load_actors(const YamlMap& top, ServerConfig& c) {
    const YAML::Node* list = top.find("actors");
    if (list == nullptr) {
      load_actor(top, "", c.filter, c.actors.emplace_back());
      return;
    }
    for (const char* key : {"skeleton", "calibration"}) {
      if (top.find(key) != nullptr)
        top.error(key, "with actors:, each actor has its own (actors[N]." + std::string(key) + ")");
    }
    const auto items = reader_->list(*list, "actors");
    if (!items || items->empty()) {
      if (items) top.error("actors", "expected a non-empty list of actors");
      return;
    }
    if (items->size() > kMaxActors) {
      top.error("actors", std::to_string(items->size()) + " actors: a daemon has at most " +
                              std::to_string(kMaxActors) + " (what a ServerStatus carries)");
      return;
    }
    std::vector<YamlMap> maps;  // of each actor, for the checks across actors
    for (std::size_t i = 0; i < items->size(); ++i) {
      const std::string prefix = "actors[" + std::to_string(i) + "].";
      const auto m = reader_->map((*items)[i], prefix.substr(0, prefix.size() - 1),
                                  {"skeleton", "calibration", "include"});
      if (!m) continue;
      maps.push_back(*m);
      ActorConfig& actor = c.actors.emplace_back();
      std::string include;
      if (!m->read("include", include)) {
        load_actor(*m, prefix, c.filter, actor);
        continue;
      }
      for (const char* key : {"skeleton", "calibration"}) {
        if (m->find(key) != nullptr) m->error(key, "an included actor has it in its file");
      }
      load_included_actor(*m, include, c.filter, actor);
    }
    check_across_actors(c, maps);
  }

  /// An actor's file: its skeleton and calibration, read with this loader (the filter defaults and
  /// earth_frame of the including file apply); its errors name it. An included file includes nothing.
  void load_included_actor(const YamlMap& m, const std::string& include, const filters::FilterParams& filter,
                           ActorConfig& actor) {
    if (include.empty()) {
      m.error("include", "expected the path of an actor's file");
      return;
    }
    const std::filesystem::path path = std::filesystem::path(reader_->source()).parent_path() / include;
    YamlReader included = YamlReader::from_file(path);
    YamlReader* including = reader_;
    reader_ = &included;
    if (!included.has_errors()) {
      const YAML::Node& root = included.root();
      if (!root || root.IsNull()) {
        included.error_at_line(1, "", "empty actor file");
      } else if (const auto top = included.map(root, "", {"skeleton", "calibration"})) {
        load_actor(*top, "", filter, actor);
      }
    }
    reader_ = including;
    for (const auto& error : included.errors()) reader_->add_error(error);
  }

  /// Names and sensor ids are unique across actors, and so are their calibration files; the sensors of all
  /// fit one ServerStatus.
  static void check_across_actors(const ServerConfig& c, const std::vector<YamlMap>& maps) {
    std::size_t sensors = 0;
    for (const auto& actor : c.actors) sensors += actor.skeleton.segments.size();
    if (sensors > kMaxSensors && !maps.empty()) {
      maps.back().error("skeleton", std::to_string(sensors) +
                                        " sensors in all actors: a daemon has at most " +
                                        std::to_string(kMaxSensors) + " (what a ServerStatus carries)");
    }
    std::map<std::string, std::string> actor_of_sensor;
    std::map<std::string, std::string> actor_of_file;
    std::map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < c.actors.size() && i < maps.size(); ++i) {
      const ActorConfig& actor = c.actors[i];
      const std::string& name = actor.skeleton.name;
      if (auto [it, fresh] = by_name.emplace(name, i); !fresh) {
        maps[i].error("skeleton", "actor name " + quote_for_error(name) + " is taken by actors[" +
                                      std::to_string(it->second) + "]");
      }
      for (const auto& seg : actor.skeleton.segments) {
        if (auto [it, fresh] = actor_of_sensor.emplace(seg.sensor, name); !fresh) {
          maps[i].error("skeleton", "sensor " + quote_for_error(seg.sensor) + " of segment " +
                                        quote_for_error(seg.name) + " belongs to actor " +
                                        quote_for_error(it->second) + " already");
        }
      }
      const std::string file = calibration_path(c, actor).lexically_normal().string();
      if (auto [it, fresh] = actor_of_file.emplace(file, name); !fresh) {
        maps[i].error("calibration", "calibration file " + quote_for_error(file) +
                                         " is already the file of actor " + quote_for_error(it->second));
      }
    }
  }

  void load_skeleton(const YamlMap& top, const std::string& prefix, const filters::FilterParams& filter,
                     SkeletonConfig& skeleton) {
    const YAML::Node* node = top.find("skeleton");
    if (node == nullptr) {
      reader_->error(top.node(), prefix + "skeleton",
                     "missing: a skeleton with at least one segment is required");
      return;
    }
    const auto m =
        reader_->map(*node, prefix + "skeleton", {"name", "floor", "segment_per_sample", "segments"});
    if (!m) return;
    m->read_name("name", skeleton.name);
    m->read("floor", skeleton.floor);
    m->read("segment_per_sample", skeleton.segment_per_sample);
    const YAML::Node* segments = m->find("segments");
    const auto items = segments != nullptr ? reader_->list(*segments, m->path("segments")) : std::nullopt;
    if (!items) {
      if (segments == nullptr) m->error("segments", "expected a non-empty list of segments");
      return;
    }
    if (items->empty()) {
      m->error("segments", "expected a non-empty list of segments");
      return;
    }
    if (items->size() > kMaxSegmentsPerActor) {
      m->error("segments", std::to_string(items->size()) + " segments: an actor has at most " +
                               std::to_string(kMaxSegmentsPerActor) + " (what a SkeletonFrame carries)");
      return;
    }
    std::vector<SegmentConfig> parsed;
    std::vector<YamlMap> maps;  // of each parsed segment, for errors found later
    std::map<std::string, std::size_t> by_name;
    std::map<std::string, std::size_t> by_sensor;
    std::map<std::string, Eigen::Vector3d> directions;  // given in the file, by segment name
    std::map<std::string, Eigen::Vector3d> offsets;
    for (std::size_t i = 0; i < items->size(); ++i) {
      const auto s = reader_->map((*items)[i], m->path("segments") + "[" + std::to_string(i) + "]",
                                  {"name", "sensor", "parent", "length", "direction", "offset", "filter"});
      if (!s) continue;
      SegmentConfig seg;
      s->require({"name", "sensor"});
      s->read_name("name", seg.name);
      s->read_name("sensor", seg.sensor);
      if (const YAML::Node* parent = s->find("parent"); parent != nullptr && !parent->IsNull()) {
        s->read_name("parent", seg.parent);
      }
      s->read("length", seg.length, Range::closed(0, 100));
      if (const YAML::Node* d = s->find("direction")) {
        if (auto v = reader_->direction(*d, s->path("direction"))) directions[seg.name] = *v;
      }
      if (const YAML::Node* o = s->find("offset")) {
        if (auto v = reader_->vector3(*o, s->path("offset"), Range::closed(-100, 100)))
          offsets[seg.name] = *v;
      }
      seg.filter = load_filter(s->find("filter"), s->path("filter"), filter);
      if (!seg.name.empty() && !by_name.emplace(seg.name, parsed.size()).second) {
        s->error("name", "duplicate segment name " + quote_for_error(seg.name));
      }
      if (!seg.sensor.empty()) {
        if (auto [it, fresh] = by_sensor.emplace(seg.sensor, parsed.size()); !fresh) {
          s->error("sensor", "sensor " + quote_for_error(seg.sensor) + " is already used by segment " +
                                 quote_for_error(parsed[it->second].name));
        }
      }
      parsed.push_back(seg);
      maps.push_back(*s);
    }
    for (std::size_t i = 0; i < parsed.size(); ++i) {
      if (!parsed[i].parent.empty() && !by_name.contains(parsed[i].parent)) {
        maps[i].error("parent", "unknown parent segment " + quote_for_error(parsed[i].parent));
      }
    }
    skeleton.segments = order_parents_first(parsed, maps, by_name);
    // Chains continue where and in the direction their parent ends unless the file says otherwise.
    std::map<std::string, const SegmentConfig*> done;
    for (auto& seg : skeleton.segments) {
      const auto parent = done.find(seg.parent);
      const SegmentConfig* p = parent != done.end() ? parent->second : nullptr;
      const auto d = directions.find(seg.name);
      seg.direction = d != directions.end() ? d->second : (p ? p->direction : Eigen::Vector3d::UnitZ());
      const auto o = offsets.find(seg.name);
      seg.offset = o != offsets.end()
                       ? o->second
                       : (p ? Eigen::Vector3d(p->direction * p->length) : Eigen::Vector3d::Zero());
      done[seg.name] = &seg;
    }
  }

  void load_calibration(const YamlMap& m, ActorConfig& actor) {
    CalibrationConfig& cal = actor.calibration;
    // Relative to the file that names it (an actor's file, or the configuration).
    if (m.read("file", cal.file) && !cal.file.empty() && std::filesystem::path(cal.file).is_relative()) {
      cal.file = (std::filesystem::path(reader_->source()).parent_path() / cal.file).string();
    }
    m.read_name("pose", cal.pose);
    m.read("hold_s", cal.hold_s, Range::above(0, 60));
    m.read("still_deg", cal.still_deg, Range::above(0, 90));
    m.read("bend_deg", cal.bend_deg, Range::above(0, 180));
    m.read("timeout_s", cal.timeout_s, Range::above(0, 3600));
    if (cal.timeout_s <= cal.hold_s) {
      m.error("timeout_s", "must be longer than hold_s (" + filters::format_value(cal.hold_s) +
                               " s): the pose must be held before the calibration times out");
    }
    std::map<std::string, const SegmentConfig*> segments;
    for (const auto& s : actor.skeleton.segments) segments.emplace(s.name, &s);
    if (const auto poses = m.map("poses")) {
      for (const auto& pose : poses->entries()) {
        const std::string pose_path = poses->path(pose.key);
        if (pose.key == "npose")
          reader_->error(pose.key_node, pose_path, "npose is built in: every segment upright");
        const auto rotations = reader_->map(pose.value, pose_path);
        if (!rotations) continue;
        auto& out = cal.poses[pose.key];
        for (const auto& seg : rotations->entries()) {
          const std::string seg_path = rotations->path(seg.key);
          if (!segments.contains(seg.key)) {
            reader_->error(seg.key_node, seg_path, "unknown segment " + quote_for_error(seg.key));
          }
          if (auto rpy = reader_->vector3(seg.value, seg_path, Range::closed(-360, 360))) {
            const Eigen::Vector3d rad = *rpy * (std::numbers::pi / 180.0);
            out[seg.key] = filters::from_euler({rad.x(), rad.y(), rad.z()});
          }
        }
      }
    }
    if (cal.pose != "npose" && !cal.poses.contains(cal.pose)) {
      std::string list = "npose";
      for (const auto& [name, unused] : cal.poses) list += ", " + name;
      m.error("pose", "unknown pose " + quote_for_error(cal.pose) + " (known: " + list + ")");
    }
    if (const auto hinges = m.map("hinges")) {
      for (const auto& h : hinges->entries()) {
        const std::string hinge_path = hinges->path(h.key);
        const auto seg = segments.find(h.key);
        if (seg == segments.end()) {
          reader_->error(h.key_node, hinge_path, "unknown segment " + quote_for_error(h.key));
        } else if (seg->second->parent.empty()) {
          reader_->error(h.key_node, hinge_path,
                         "a hinge needs a parent segment; " + quote_for_error(h.key) + " is a root");
        }
        if (auto axis = reader_->direction(h.value, hinge_path)) cal.hinges.push_back({h.key, *axis});
      }
    }
  }

  /// Parents before children, without recursion (a chain may be as long as the file allows); each
  /// segment whose parent chain runs into a cycle is reported.
  std::vector<SegmentConfig> order_parents_first(const std::vector<SegmentConfig>& segs,
                                                 const std::vector<YamlMap>& maps,
                                                 const std::map<std::string, std::size_t>& by_name) {
    enum class State { kNew, kOnChain, kPlaced, kOnCycle };
    std::vector<State> state(segs.size(), State::kNew);
    std::vector<SegmentConfig> ordered;
    const auto parent_of = [&](std::size_t i) -> std::optional<std::size_t> {
      const auto it = by_name.find(segs[i].parent);
      if (segs[i].parent.empty() || it == by_name.end()) return std::nullopt;  // a root, or reported
      return it->second;
    };
    for (std::size_t i = 0; i < segs.size(); ++i) {
      std::vector<std::size_t> chain;  // i, its parent, its grandparent, ... up to a segment seen before
      std::optional<std::size_t> next = i;
      while (next && state[*next] == State::kNew) {
        state[*next] = State::kOnChain;
        chain.push_back(*next);
        next = parent_of(*next);
      }
      const bool placed = !next || state[*next] == State::kPlaced;  // ends at a root or a placed segment
      for (auto k = chain.rbegin(); k != chain.rend(); ++k) {
        state[*k] = placed ? State::kPlaced : State::kOnCycle;
        if (placed) {
          ordered.push_back(segs[*k]);
        } else {
          maps[*k].error("parent",
                         "the parent chain of segment " + quote_for_error(segs[*k].name) + " has a cycle");
        }
      }
    }
    return ordered;
  }

  YamlReader* reader_;  ///< the document's, or an included actor's file's while that is read
  std::optional<std::pair<std::string, YAML::Node>> earth_frame_;  ///< its text and where it stands
  std::optional<int> workers_;  ///< server.workers as written; its default needs the actors
};

}  // namespace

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
      [](YamlReader& r) { return Loader(r).load(); });
}

ServerConfig load_config_text(const std::string& text, const std::string& source) {
  return *read_document(
      source, [&] { return YamlReader(text, source); }, [](YamlReader& r) { return Loader(r).load(); });
}

}  // namespace mocap::server
