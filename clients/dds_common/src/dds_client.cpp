// SPDX-License-Identifier: MIT
#include "mocap/clients/dds_client.hpp"

#include <atomic>
#include <cmath>
#include <csignal>

#include "dds/conversions.hpp"

namespace mocap::clients {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true); }

}  // namespace

void DdsOptions::add_to(CLI::App& app) {
  app.add_option("-c,--config", config_path, "mocapd YAML configuration: domain, transport and topic QoS")
      ->check(CLI::ExistingFile);
  app.add_option("--domain", domain, "override dds.domain (0..232)")->check(CLI::Range(0, 232));
}

server::ServerConfig DdsOptions::load() const {
  server::ServerConfig config;
  if (!config_path.empty()) config = server::load_config(config_path);
  if (domain) config.domain = *domain;
  return config;
}

mocap::ImuSample to_wire(const std::string& sensor_id, std::uint32_t seq, const filters::ImuSample& sample) {
  mocap::ImuSample out;
  out.sensor_id(sensor_id);
  out.seq(seq);
  out.stamp_ns(sample.stamp_ns);
  out.gyro(server::to_wire(sample.gyr_S));
  out.accel(server::to_wire(sample.acc_S));
  out.mag(server::to_wire(sample.mag_S));
  return out;
}

const char* to_string(mocap::SegmentHealth health) {
  switch (health) {
    case mocap::SEGMENT_INITIALISING:
      return "initialising";
    case mocap::SEGMENT_OK:
      return "ok";
    case mocap::SEGMENT_STALE:
      return "stale";
  }
  return "?";
}

const char* to_string(mocap::CalibrationState state) {
  switch (state) {
    case mocap::CALIBRATION_NONE:
      return "none";
    case mocap::CALIBRATION_HOLD_POSE:
      return "hold_pose";
    case mocap::CALIBRATION_AWAIT_BEND:
      return "await_bend";
    case mocap::CALIBRATION_DONE:
      return "done";
    case mocap::CALIBRATION_FAILED:
      return "failed";
  }
  return "?";
}

filters::Quat orientation_of(const mocap::SegmentState& state) {
  const auto& q = state.orientation();
  return {q.w(), q.x(), q.y(), q.z()};
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  return std::nullopt;
}

void install_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGHUP, &action, nullptr);
}

bool stop_requested() { return g_stop.load(); }

std::optional<double> parse_pace(const std::string& text) {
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

CLI::Validator pace_validator() {
  return CLI::Validator(
      [](const std::string& text) {
        return parse_pace(text) ? std::string{} : "expected realtime, max or a positive factor";
      },
      "realtime|max|FACTOR");
}

}  // namespace mocap::clients
