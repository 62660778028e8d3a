// SPDX-License-Identifier: MIT
#include "mocap/server/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "mocap/filters/euler.hpp"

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

/// Walks the YAML tree once, filling the structs and collecting every error with its line.
class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}

  void error(const YAML::Node& node, const std::string& key, const std::string& message) {
    // yaml-cpp lines are 0-based; a null node (a missing key) has no mark: point at its parent instead.
    const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
    errors_.push_back({source_, line, key, message});
  }

  /// Errors on keys outside `known` and on duplicate keys (which yaml-cpp would silently merge).
  bool check_map(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> known) {
    if (!node.IsMap()) {
      error(node, path, "expected a mapping");
      return false;
    }
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const auto key = kv.first.as<std::string>();
      if (!seen.insert(key).second) error(kv.first, join(path, key), "duplicate key");
      if (std::find_if(known.begin(), known.end(), [&](const char* k) { return key == k; }) == known.end()) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        error(kv.first, join(path, key), "unknown key (known: " + list + ")");
      }
    }
    return true;
  }

  /// Reads node[key] into `out` when present; a bad value is an error and leaves `out` unchanged.
  template <class T>
  bool read(const YAML::Node& map, const char* key, const std::string& path, T& out) {
    const YAML::Node node = map[key];
    if (!node) return false;
    if (!node.IsScalar()) {
      error(node, join(path, key), "expected a single value");
      return false;
    }
    try {
      out = node.as<T>();
      return true;
    } catch (const YAML::Exception&) {
      error(node, join(path, key), "'" + node.Scalar() + "' is not " + kind_name<T>());
      return false;
    }
  }

  template <class T>
  void read_positive(const YAML::Node& map, const char* key, const std::string& path, T& out) {
    if (read(map, key, path, out) && !(out > T{0})) error(map[key], join(path, key), "must be > 0");
  }

  /// Reads one of the names in `choices` into `out`.
  template <class E>
  void read_enum(const YAML::Node& map, const char* key, const std::string& path,
                 const std::map<std::string, E>& choices, E& out) {
    std::string text;
    if (!read(map, key, path, text)) return;
    if (auto it = choices.find(text); it != choices.end()) {
      out = it->second;
      return;
    }
    std::string list;
    for (const auto& [name, value] : choices) list += (list.empty() ? "" : ", ") + name;
    error(map[key], join(path, key), "'" + text + "' is not one of " + list);
  }

  /// Reads a list of three numbers.
  std::optional<Eigen::Vector3d> read_vector3(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence() || node.size() != 3) {
      error(node, path, "expected a list of three numbers, e.g. [0, 0, 1]");
      return std::nullopt;
    }
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      try {
        v(static_cast<Eigen::Index>(i)) = node[i].as<double>();
      } catch (const YAML::Exception&) {
        error(node[i], path, "'" + (node[i].IsScalar() ? node[i].Scalar() : "?") + "' is not a number");
        return std::nullopt;
      }
    }
    if (!v.allFinite()) {
      error(node, path, "must be finite");
      return std::nullopt;
    }
    return v;
  }

  /// A unit direction: one of the body-frame names or a non-zero [x, y, z] (normalised).
  std::optional<Eigen::Vector3d> read_direction(const YAML::Node& node, const std::string& path) {
    static const std::map<std::string, Eigen::Vector3d> kNames = {
        {"forward", Eigen::Vector3d::UnitX()}, {"back", -Eigen::Vector3d::UnitX()},
        {"left", Eigen::Vector3d::UnitY()},    {"right", -Eigen::Vector3d::UnitY()},
        {"up", Eigen::Vector3d::UnitZ()},      {"down", -Eigen::Vector3d::UnitZ()}};
    if (node.IsScalar()) {
      if (auto it = kNames.find(node.Scalar()); it != kNames.end()) return it->second;
      error(node, path,
            "'" + node.Scalar() + "' is not one of back, down, forward, left, right, up or [x, y, z]");
      return std::nullopt;
    }
    auto v = read_vector3(node, path);
    if (v && v->norm() < 1e-9) {
      error(node, path, "must not be zero");
      return std::nullopt;
    }
    if (v) v->normalize();
    return v;
  }

  /// Reads a list of IPv4 addresses.
  void read_addresses(const YAML::Node& map, const char* key, const std::string& path,
                      std::vector<std::string>& out) {
    const YAML::Node node = map[key];
    if (!node) return;
    if (!node.IsSequence()) {
      error(node, join(path, key), "expected a list");
      return;
    }
    out.clear();
    for (const auto& item : node) {
      const auto text = item.as<std::string>();
      if (!is_ipv4(text)) error(item, join(path, key), "'" + text + "' is not an IPv4 address");
      out.push_back(text);
    }
  }

  ServerConfig load(const YAML::Node& root) {
    ServerConfig config;
    config.source = source_;
    if (!root || root.IsNull()) {
      errors_.push_back({source_, 1, "", "empty configuration"});
      return config;
    }
    if (!check_map(
            root, "",
            {"server", "dds", "topics", "ingest", "earth_frame", "filter", "skeleton", "calibration"})) {
      return config;
    }
    load_server(root["server"], config);
    load_dds(root["dds"], config);
    load_topics(root["topics"], config.topics);
    load_ingest(root["ingest"], config.ingest);
    if (const auto e = root["earth_frame"]) earth_frame_ = e;
    config.filter = load_filter(root["filter"], "filter", std::nullopt);
    load_skeleton(root["skeleton"], root, config);
    load_calibration(root["calibration"], config);
    return config;
  }

  std::vector<ConfigError>& errors() { return errors_; }

 private:
  static bool is_ipv4(const std::string& text) {
    static const std::regex kIpv4(
        "((25[0-5]|2[0-4][0-9]|1?[0-9]?[0-9])\\.){3}(25[0-5]|2[0-4][0-9]|1?[0-9]?[0-9])");
    return std::regex_match(text, kIpv4);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  template <class T>
  static std::string kind_name() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    if constexpr (std::is_integral_v<T>) return "an integer";
    if constexpr (std::is_floating_point_v<T>) return "a number";
    return "text";
  }

  void load_server(const YAML::Node& node, ServerConfig& c) {
    if (!node ||
        !check_map(node, "server", {"name", "skeleton_rate_hz", "status_period_s", "stale_after_s"})) {
      return;
    }
    read(node, "name", "server", c.name);
    read_positive(node, "skeleton_rate_hz", "server", c.skeleton_rate_hz);
    read_positive(node, "status_period_s", "server", c.status_period_s);
    read_positive(node, "stale_after_s", "server", c.stale_after_s);
  }

  void load_dds(const YAML::Node& node, ServerConfig& c) {
    if (!node || !check_map(node, "dds", {"domain", "transport", "udp", "discovery_server"})) return;
    if (read(node, "domain", "dds", c.domain) && (c.domain < 0 || c.domain > 232)) {
      error(node["domain"], "dds.domain", "must be in 0..232");
    }
    read_enum(
        node, "transport", "dds",
        std::map<std::string, dds::TransportKind>{{"shm", dds::TransportKind::kShm},
                                                  {"udp", dds::TransportKind::kUdp},
                                                  {"discovery_server", dds::TransportKind::kDiscoveryServer}},
        c.transport.kind);
    if (const auto udp = node["udp"]; udp && check_map(udp, "dds.udp", {"interfaces", "initial_peers"})) {
      read_addresses(udp, "interfaces", "dds.udp", c.transport.interfaces);
      read_addresses(udp, "initial_peers", "dds.udp", c.transport.initial_peers);
    }
    if (const auto ds = node["discovery_server"];
        ds && check_map(ds, "dds.discovery_server", {"address", "port", "guid_prefix"})) {
      if (read(ds, "address", "dds.discovery_server", c.transport.server_address) &&
          !is_ipv4(c.transport.server_address)) {
        error(ds["address"], "dds.discovery_server.address",
              "'" + c.transport.server_address + "' is not an IPv4 address");
      }
      read_positive(ds, "port", "dds.discovery_server", c.transport.server_port);
      if (read(ds, "guid_prefix", "dds.discovery_server", c.transport.server_guid_prefix) &&
          !std::regex_match(c.transport.server_guid_prefix,
                            std::regex("([0-9a-fA-F]{2}\\.){11}[0-9a-fA-F]{2}"))) {
        error(ds["guid_prefix"], "dds.discovery_server.guid_prefix",
              "expected 12 hex bytes separated by dots");
      }
    }
  }

  void load_qos(const YAML::Node& node, const std::string& path, dds::QosSpec& q) {
    if (!node || !check_map(node, path,
                            {"reliability", "history", "depth", "durability", "heartbeat_ms",
                             "max_blocking_ms", "max_instances"})) {
      return;
    }
    read_enum(node, "reliability", path,
              std::map<std::string, dds::Reliability>{{"best_effort", dds::Reliability::kBestEffort},
                                                      {"reliable", dds::Reliability::kReliable}},
              q.reliability);
    read_enum(node, "history", path,
              std::map<std::string, dds::History>{{"keep_last", dds::History::kKeepLast},
                                                  {"keep_all", dds::History::kKeepAll}},
              q.history);
    read_enum(node, "durability", path,
              std::map<std::string, dds::Durability>{{"volatile", dds::Durability::kVolatile},
                                                     {"transient_local", dds::Durability::kTransientLocal}},
              q.durability);
    read_positive(node, "depth", path, q.depth);
    read_positive(node, "heartbeat_ms", path, q.heartbeat_ms);
    read_positive(node, "max_blocking_ms", path, q.max_blocking_ms);
    read_positive(node, "max_instances", path, q.max_instances);
  }

  void load_topics(const YAML::Node& node, TopicsConfig& t) {
    if (!node || !check_map(node, "topics", {"imu", "segment", "skeleton", "status", "command"})) return;
    load_qos(node["imu"], "topics.imu", t.imu);
    load_qos(node["segment"], "topics.segment", t.segment);
    load_qos(node["skeleton"], "topics.skeleton", t.skeleton);
    load_qos(node["status"], "topics.status", t.status);
    load_qos(node["command"], "topics.command", t.command);
  }

  void load_ingest(const YAML::Node& node, IngestConfig& in) {
    if (!node || !check_map(node, "ingest", {"gyro_max", "accel_max", "dt_max_s"})) return;
    read_positive(node, "gyro_max", "ingest", in.gyro_max);
    read_positive(node, "accel_max", "ingest", in.accel_max);
    read_positive(node, "dt_max_s", "ingest", in.dt_max_s);
  }

  /// The params of a `filter:` mapping: `base` (the top-level filter) unless it names another type,
  /// then the global earth_frame, then every key, each by its C++ field name.
  filters::FilterParams load_filter(const YAML::Node& node, const std::string& path,
                                    const std::optional<filters::FilterParams>& base) {
    filters::FilterParams params = base.value_or(*filters::default_params(kDefaultFilter));
    const bool has_node = node && !node.IsNull();
    if (has_node && !node.IsMap()) {
      error(node, path, "expected a mapping");
      return params;
    }
    bool fresh = !base.has_value();
    if (has_node && node["type"]) {
      std::string type;
      if (read(node, "type", path, type)) {
        if (auto p = filters::default_params(type)) {
          fresh = fresh || filters::filter_name(*p) != filters::filter_name(params);
          if (fresh) params = *p;
        } else {
          error(node["type"], join(path, "type"),
                "unknown filter type '" + type + "' (known: " + filters::filter_names_list() + ")");
        }
      }
    }
    if (fresh && earth_frame_) {
      if (auto e = filters::set_param(params, "earth_frame", earth_frame_->Scalar())) {
        error(*earth_frame_, "earth_frame", *e);
      }
    }
    if (!has_node) return params;
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const auto key = kv.first.as<std::string>();
      if (!seen.insert(key).second) error(kv.first, join(path, key), "duplicate key");
      if (key == "type") continue;
      if (!kv.second.IsScalar()) {
        error(kv.second, join(path, key), "expected a single value");
      } else if (auto e = filters::set_param(params, key, kv.second.Scalar())) {
        error(kv.first, join(path, key), *e);
      }
    }
    for (const auto& pe : filters::validate(params)) {
      const YAML::Node field = node[pe.field];
      error(field ? field : node, join(path, pe.field), pe.message);
    }
    return params;
  }

  void load_skeleton(const YAML::Node& node, const YAML::Node& root, ServerConfig& c) {
    if (!node) {
      error(root, "skeleton", "missing: a skeleton with at least one segment is required");
      return;
    }
    if (!check_map(node, "skeleton", {"name", "floor", "segments"})) return;
    read(node, "name", "skeleton", c.skeleton.name);
    read(node, "floor", "skeleton", c.skeleton.floor);
    const YAML::Node segments = node["segments"];
    if (!segments || !segments.IsSequence() || segments.size() == 0) {
      error(segments ? segments : node, "skeleton.segments", "expected a non-empty list of segments");
      return;
    }
    std::vector<SegmentConfig> parsed;
    std::vector<YAML::Node> nodes;
    std::map<std::string, std::size_t> by_name;
    std::map<std::string, std::size_t> by_sensor;
    std::map<std::string, Eigen::Vector3d> directions;  // given in the file, by segment name
    std::map<std::string, Eigen::Vector3d> offsets;
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const YAML::Node s = segments[i];
      const std::string path = "skeleton.segments[" + std::to_string(i) + "]";
      if (!check_map(s, path, {"name", "sensor", "parent", "length", "direction", "offset", "filter"}))
        continue;
      SegmentConfig seg;
      if (!s["name"]) error(s, path + ".name", "missing");
      if (!s["sensor"]) error(s, path + ".sensor", "missing");
      read(s, "name", path, seg.name);
      read(s, "sensor", path, seg.sensor);
      if (s["parent"] && !s["parent"].IsNull()) read(s, "parent", path, seg.parent);
      if (read(s, "length", path, seg.length) && seg.length < 0.0)
        error(s["length"], path + ".length", "must be >= 0");
      if (s["direction"]) {
        if (auto d = read_direction(s["direction"], path + ".direction")) directions[seg.name] = *d;
      }
      if (s["offset"]) {
        if (auto o = read_vector3(s["offset"], path + ".offset")) offsets[seg.name] = *o;
      }
      seg.filter = load_filter(s["filter"], path + ".filter", c.filter);
      if (!seg.name.empty() && !by_name.emplace(seg.name, parsed.size()).second) {
        error(s["name"], path + ".name", "duplicate segment name '" + seg.name + "'");
      }
      if (!seg.sensor.empty()) {
        if (auto [it, fresh] = by_sensor.emplace(seg.sensor, parsed.size()); !fresh) {
          error(s["sensor"], path + ".sensor",
                "sensor '" + seg.sensor + "' is already used by segment '" + parsed[it->second].name + "'");
        }
      }
      parsed.push_back(seg);
      nodes.push_back(s);
    }
    for (std::size_t i = 0; i < parsed.size(); ++i) {
      if (!parsed[i].parent.empty() && !by_name.contains(parsed[i].parent)) {
        error(nodes[i]["parent"], "skeleton.segments[" + std::to_string(i) + "].parent",
              "unknown parent segment '" + parsed[i].parent + "'");
      }
    }
    c.skeleton.segments = order_parents_first(parsed, nodes, by_name);
    // Chains continue where and in the direction their parent ends unless the file says otherwise.
    std::map<std::string, const SegmentConfig*> done;
    for (auto& seg : c.skeleton.segments) {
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

  void load_calibration(const YAML::Node& node, ServerConfig& c) {
    if (!node) return;
    const std::string path = "calibration";
    if (!check_map(node, path,
                   {"file", "pose", "hold_s", "still_deg", "bend_deg", "timeout_s", "poses", "hinges"})) {
      return;
    }
    CalibrationConfig& cal = c.calibration;
    read(node, "file", path, cal.file);
    read(node, "pose", path, cal.pose);
    read_positive(node, "hold_s", path, cal.hold_s);
    read_positive(node, "still_deg", path, cal.still_deg);
    read_positive(node, "bend_deg", path, cal.bend_deg);
    read_positive(node, "timeout_s", path, cal.timeout_s);
    const auto segment_known = [&](const std::string& name) {
      return std::any_of(c.skeleton.segments.begin(), c.skeleton.segments.end(),
                         [&](const SegmentConfig& s) { return s.name == name; });
    };
    if (const auto poses = node["poses"]) {
      if (!poses.IsMap()) error(poses, path + ".poses", "expected a mapping of pose name to segments");
      for (const auto& pose : poses.IsMap() ? poses : YAML::Node()) {
        const auto name = pose.first.as<std::string>();
        const std::string pose_path = path + ".poses." + name;
        if (name == "npose") error(pose.first, pose_path, "npose is built in: every segment upright");
        if (!pose.second.IsMap()) {
          error(pose.second, pose_path,
                "expected a mapping of segment name to [roll, pitch, yaw] in degrees");
          continue;
        }
        auto& rotations = cal.poses[name];
        for (const auto& seg : pose.second) {
          const auto seg_name = seg.first.as<std::string>();
          const std::string seg_path = pose_path + "." + seg_name;
          if (!segment_known(seg_name)) error(seg.first, seg_path, "unknown segment '" + seg_name + "'");
          if (auto rpy = read_vector3(seg.second, seg_path)) {
            const Eigen::Vector3d rad = *rpy * (std::numbers::pi / 180.0);
            rotations[seg_name] = filters::from_euler({rad.x(), rad.y(), rad.z()});
          }
        }
      }
    }
    if (cal.pose != "npose" && !cal.poses.contains(cal.pose)) {
      std::string list = "npose";
      for (const auto& [name, unused] : cal.poses) list += ", " + name;
      error(node["pose"], path + ".pose", "unknown pose '" + cal.pose + "' (known: " + list + ")");
    }
    if (const auto hinges = node["hinges"]) {
      if (!hinges.IsMap()) error(hinges, path + ".hinges", "expected a mapping of segment name to axis");
      for (const auto& h : hinges.IsMap() ? hinges : YAML::Node()) {
        HingeConfig hinge{h.first.as<std::string>()};
        const std::string hinge_path = path + ".hinges." + hinge.segment;
        const auto seg = std::find_if(c.skeleton.segments.begin(), c.skeleton.segments.end(),
                                      [&](const SegmentConfig& s) { return s.name == hinge.segment; });
        if (seg == c.skeleton.segments.end()) {
          error(h.first, hinge_path, "unknown segment '" + hinge.segment + "'");
        } else if (seg->parent.empty()) {
          error(h.first, hinge_path, "a hinge needs a parent segment; '" + hinge.segment + "' is a root");
        }
        if (auto axis = read_direction(h.second, hinge_path)) {
          hinge.axis = *axis;
          cal.hinges.push_back(hinge);
        }
      }
    }
  }

  /// Topological order (parents first); segments on a cycle are reported once each.
  std::vector<SegmentConfig> order_parents_first(const std::vector<SegmentConfig>& segs,
                                                 const std::vector<YAML::Node>& nodes,
                                                 const std::map<std::string, std::size_t>& by_name) {
    std::vector<int> state(segs.size(), 0);  // 0 new, 1 on the current path, 2 done
    std::vector<SegmentConfig> ordered;
    std::function<bool(std::size_t)> visit = [&](std::size_t i) {
      if (state[i] == 2) return true;
      if (state[i] == 1) return false;
      state[i] = 1;
      bool ok = true;
      if (auto it = by_name.find(segs[i].parent); !segs[i].parent.empty() && it != by_name.end()) {
        ok = visit(it->second);
      }
      state[i] = 2;
      if (ok) {
        ordered.push_back(segs[i]);
      } else {
        error(nodes[i]["parent"], "skeleton.segments[" + std::to_string(i) + "].parent",
              "the parent chain of segment '" + segs[i].name + "' has a cycle");
      }
      return ok;
    };
    for (std::size_t i = 0; i < segs.size(); ++i) visit(i);
    return ordered;
  }

  std::string source_;
  std::vector<ConfigError> errors_;
  std::optional<YAML::Node> earth_frame_;
};

ServerConfig load_root(const std::function<YAML::Node()>& parse, const std::string& source) {
  Loader loader(source);
  ServerConfig config;
  try {
    config = loader.load(parse());
  } catch (const YAML::ParserException& e) {
    loader.errors().push_back({source, e.mark.line + 1, "", "YAML syntax: " + e.msg});
  }
  if (!loader.errors().empty()) throw ConfigErrors(std::move(loader.errors()));
  return config;
}

}  // namespace

std::filesystem::path calibration_path(const ServerConfig& config) {
  const std::string& file = config.calibration.file;
  if (!file.empty()) {
    const std::filesystem::path p(file);
    return p.is_absolute() ? p : std::filesystem::path(config.source).parent_path() / p;
  }
  std::filesystem::path dir;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state != nullptr && *state != '\0') {
    dir = state;
  } else if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    dir = std::filesystem::path(home) / ".local" / "state";
  } else {
    dir = std::filesystem::temp_directory_path();
  }
  return dir / "mocapd" / (config.name + ".calibration.yaml");
}

ServerConfig load_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigErrors({{path.string(), 0, "", "cannot open file"}});
  std::stringstream text;
  text << in.rdbuf();
  return load_config_text(text.str(), path.string());
}

ServerConfig load_config_text(const std::string& text, const std::string& source) {
  return load_root([&] { return YAML::Load(text); }, source);
}

}  // namespace mocap::server
