// SPDX-License-Identifier: MIT
// The daemon's configuration as plain structs, and the YAML loader that fills them. Every key is
// documented in config/README.md; defaults live here, in the member initialisers, and nowhere else.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mocap/dds/qos_spec.hpp"
#include "mocap/filters/orientation_filter.hpp"

namespace mocap::server {

struct SegmentConfig {
  std::string name;
  std::string sensor;            ///< sensor_id of the IMU on this segment
  std::string parent;            ///< empty for a root
  double length = 0.0;           ///< m
  filters::FilterParams filter;  ///< the top-level filter with this segment's overrides applied
};

struct SkeletonConfig {
  std::string name = "actor";
  std::vector<SegmentConfig> segments;  ///< parents come before their children
};

/// Limits of the per-sensor ingest checks (ingest.hpp).
struct IngestConfig {
  double gyro_max = 40.0;    ///< rad/s; a larger |component| is rejected as out of range
  double accel_max = 200.0;  ///< m/s²; a larger |component| is rejected as out of range
  double dt_max_s = 0.5;     ///< s; a longer stamp gap restarts the sensor's filter
};

struct TopicsConfig {
  dds::QosSpec imu{.depth = 100};
  dds::QosSpec segment{};
  dds::QosSpec skeleton{.reliability = dds::Reliability::kReliable,
                        .durability = dds::Durability::kTransientLocal};
  dds::QosSpec status{.reliability = dds::Reliability::kReliable,
                      .durability = dds::Durability::kTransientLocal};
};

struct ServerConfig {
  std::string source;           ///< file the configuration was read from
  std::string name = "mocapd";  ///< key of this server's ServerStatus
  int domain = 0;               ///< DDS domain id
  dds::TransportSpec transport;
  TopicsConfig topics;
  IngestConfig ingest;
  filters::FilterParams filter;  ///< default filter of every segment
  SkeletonConfig skeleton;
  double skeleton_rate_hz = 60.0;  ///< SkeletonFrame publication rate
  double status_period_s = 1.0;    ///< ServerStatus publication period
  double stale_after_s = 0.5;      ///< a segment without accepted samples for this long is stale
};

/// One mistake in a configuration file, located as precisely as the YAML allows.
struct ConfigError {
  std::string file;
  int line = 0;     ///< 1-based; 0 when the file could not be read at all
  std::string key;  ///< dotted path, e.g. skeleton.segments[2].parent
  std::string message;
  /// "FILE:LINE: KEY: message" ("FILE: message" when the file could not be read)
  [[nodiscard]] std::string text() const;
};

/// Thrown by load_config with every error found, not just the first.
class ConfigErrors : public std::runtime_error {
 public:
  explicit ConfigErrors(std::vector<ConfigError> errors);
  [[nodiscard]] const std::vector<ConfigError>& errors() const { return errors_; }

 private:
  std::vector<ConfigError> errors_;
};

/// Reads and validates a configuration file; throws ConfigErrors.
ServerConfig load_config(const std::filesystem::path& path);
/// The same for YAML text; `source` names it in errors.
ServerConfig load_config_text(const std::string& text, const std::string& source);

/// The effective configuration, one "key = value" line per key (for logging at startup).
std::vector<std::string> describe_config(const ServerConfig& config);

}  // namespace mocap::server
