// SPDX-License-Identifier: MIT
#include "mocap/clients/dds_client.hpp"

#include <cmath>
#include <map>

#include "mocap/server/partition_option.hpp"

namespace mocap::clients {

namespace {

const std::map<std::string, dds::TransportKind> kTransports = {
    {"shm", dds::TransportKind::kShm},
    {"udp", dds::TransportKind::kUdp},
    {"discovery_server", dds::TransportKind::kDiscoveryServer}};

}  // namespace

void DdsOptions::add_to(CLI::App& app) {
  // No ExistingFile check: a missing file is a configuration error (exit 2) like a malformed one.
  app.add_option("-c,--config", config_path, "mocapd YAML configuration: domain, transport and topic QoS");
  app.add_option("--domain", domain, "override dds.domain (0..232)")->check(CLI::Range(0, 232));
  app.add_option("--transport", transport, "override dds.transport: shm, udp or discovery_server")
      ->check(CLI::IsMember({"shm", "udp", "discovery_server"}));
  server::add_partition_option(app, partition);
}

server::ServerConfig DdsOptions::load() const {
  server::ServerConfig config;
  if (!config_path.empty()) config = server::load_config(config_path);
  if (domain) config.domain = *domain;
  if (!transport.empty()) config.transport.kind = kTransports.at(transport);
  if (partition) config.transport.partition = *partition;
  return config;
}

std::optional<double> parse_speed(const std::string& text) {
  if (text == "realtime") return 1.0;
  if (text == "max") return 0.0;
  try {
    std::size_t used = 0;
    const double factor = std::stod(text, &used);
    if (used == text.size() && factor > 0.0 && std::isfinite(factor)) return factor;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

void add_speed_option(CLI::App& app, double& speed) {
  app.add_option_function<std::string>(
         "--speed", [&speed](const std::string& text) { speed = *parse_speed(text); },
         "pace: realtime (the recorded or simulated pace), max (as fast as the QoS allows) or a factor on "
         "real time, e.g. 2 [realtime]")
      ->check(CLI::Validator(
          [](const std::string& text) {
            return parse_speed(text) ? std::string{} : "expected realtime, max or a positive factor";
          },
          "realtime|max|FACTOR"));
}

}  // namespace mocap::clients
