// SPDX-License-Identifier: MIT
// The loader of a configuration document: config.cpp reads the document's top level and its structured
// sections (dds, topics, security, ros2, filter), config_actors.cpp the actors, their skeletons and
// calibrations. The YamlReader does the YAML and collects the errors.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config/yaml_reader.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

/// mocapd's keys, their ranges (config_keys.hpp, config/README.md) and the defaults that depend on other
/// keys.
class ConfigLoader {
 public:
  explicit ConfigLoader(YamlReader& reader) : reader_(&reader) {}

  ServerConfig load();

 private:
  // config.cpp
  void load_server(const YamlMap& m, ServerConfig& c);
  static void load_dds(const YamlMap& m, ServerConfig& c);
  /// DDS-Security: all six files or none (docs/security.md), each relative to this file's directory and
  /// checked now, so that a wrong one is reported here and not by Fast DDS when mocapd starts.
  void load_security(const YamlMap& m, ServerConfig& c);
  static void load_qos(const YamlMap& topics, const char* topic, dds::QosSpec& q);
  static void load_topics(const YamlMap& m, TopicsConfig& t);
  /// ros2.imu and ros2.magnetic_field: ROS 2 topic -> a configured sensor, at most one topic of each per
  /// sensor; a magnetometer only for a sensor that has an Imu topic (its samples are paired with them).
  void load_ros2(const YamlMap& m, ServerConfig& c);
  static void load_ingest(const YamlMap& m, IngestConfig& in);
  /// The params of a `filter:` mapping: `base` (the top-level filter) unless it names another type,
  /// then the global earth_frame, then every key, each by its C++ field name.
  filters::FilterParams load_filter(const YAML::Node* node, const std::string& path,
                                    const std::optional<filters::FilterParams>& base);

  // config_actors.cpp
  /// One actor: `skeleton` and `calibration` of `m` (the document, an item of `actors:` or an included
  /// file), whose keys are at `prefix`.
  void load_actor(const YamlMap& m, const std::string& prefix, const filters::FilterParams& filter,
                  ActorConfig& actor);
  /// `actors:`, a list whose items are an actor (skeleton, calibration) or `include: FILE` (an actor's
  /// file, relative to this one); without it, the document's own skeleton and calibration are the one actor.
  void load_actors(const YamlMap& top, ServerConfig& c);
  /// An actor's file: its skeleton and calibration, read with this loader (the filter defaults and
  /// earth_frame of the including file apply); its errors name it. An included file includes nothing.
  void load_included_actor(const YamlMap& m, const std::string& include, const filters::FilterParams& filter,
                           ActorConfig& actor);
  /// Names and sensor ids are unique across actors, and so are their calibration files; the sensors of all
  /// fit one ServerStatus.
  static void check_across_actors(const ServerConfig& c, const std::vector<YamlMap>& maps);
  void load_skeleton(const YamlMap& top, const std::string& prefix, const filters::FilterParams& filter,
                     SkeletonConfig& skeleton);
  void load_calibration(const YamlMap& m, ActorConfig& actor);
  /// Parents before children, without recursion (a chain may be as long as the file allows); each
  /// segment whose parent chain runs into a cycle is reported.
  std::vector<SegmentConfig> order_parents_first(const std::vector<SegmentConfig>& segs,
                                                 const std::vector<YamlMap>& maps,
                                                 const std::map<std::string, std::size_t>& by_name);

  YamlReader* reader_;  ///< the document's, or an included actor's file's while that is read
  std::optional<std::pair<std::string, YAML::Node>> earth_frame_;  ///< its text and where it stands
  bool workers_given_ = false;  ///< server.workers is in the file; its default needs the actors
};

/// A unit vector: forward, back, left, right, up, down (the body frame's axes, docs/skeleton.md) or a
/// non-zero [x, y, z] of finite numbers, normalised.
std::optional<Eigen::Vector3d> read_direction(YamlReader& reader, const YAML::Node& node,
                                              const std::string& path);

}  // namespace mocap::server
