// SPDX-License-Identifier: MIT
#include "mocap/server/calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <system_error>

namespace mocap::server {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ConfigError error_at(const std::filesystem::path& path, const YAML::Node& node, const std::string& key,
                     const std::string& message) {
  return {path.string(), node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0, key, message};
}

/// A double-quoted YAML scalar: quotes, backslashes and control characters escaped.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char escaped[5];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", u);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

void save_calibration(const std::filesystem::path& path, const Calibration& calibration) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create " + path.parent_path().string() + ": " + ec.message());
  const std::filesystem::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp);
    if (!out) throw std::runtime_error("cannot write " + temp.string());
    out.precision(17);
    out << "# mocapd pose calibration (docs/skeleton.md), written by mocapd and read at its start.\n"
        << "# mountings: sensor id -> [w, x, y, z], the rotation sensor -> segment.\n"
        << "pose: " << quoted(calibration.pose) << "\n"
        << "heading_deg: " << calibration.heading_rad / kDeg << "\n"
        << "mountings:" << (calibration.mountings.empty() ? " {}" : "") << "\n";
    for (const auto& [sensor, q] : calibration.mountings) {
      out << "  " << quoted(sensor) << ": [" << q(0) << ", " << q(1) << ", " << q(2) << ", " << q(3) << "]\n";
    }
    if (!out.flush()) throw std::runtime_error("cannot write " + temp.string());
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) throw std::runtime_error("cannot replace " + path.string() + ": " + ec.message());
}

std::optional<Calibration> load_calibration(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::vector<ConfigError> errors;
  Calibration c;
  try {
    const YAML::Node root = YAML::LoadFile(path.string());
    if (!root.IsMap()) throw ConfigErrors({{path.string(), 1, "", "expected a mapping"}});
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      if (key != "pose" && key != "heading_deg" && key != "mountings") {
        errors.push_back(error_at(path, kv.first, key, "unknown key (known: pose, heading_deg, mountings)"));
      }
    }
    if (root["pose"] && root["pose"].IsScalar()) {
      c.pose = root["pose"].Scalar();
    } else {
      errors.push_back(error_at(path, root, "pose", "missing"));
    }
    try {
      c.heading_rad = root["heading_deg"].as<double>() * kDeg;
      if (!std::isfinite(c.heading_rad)) throw YAML::Exception(YAML::Mark(), "not finite");
    } catch (const YAML::Exception&) {
      errors.push_back(error_at(path, root["heading_deg"] ? root["heading_deg"] : root, "heading_deg",
                                "expected a finite number"));
    }
    const YAML::Node mountings = root["mountings"];
    if (!mountings || !mountings.IsMap()) {
      errors.push_back(error_at(path, mountings ? mountings : root, "mountings",
                                "expected a mapping of sensor id to [w, x, y, z]"));
    }
    for (const auto& m : mountings&& mountings.IsMap() ? mountings : YAML::Node()) {
      const auto sensor = m.first.as<std::string>();
      const std::string key = "mountings." + sensor;
      filters::Quat q;
      bool ok = m.second.IsSequence() && m.second.size() == 4;
      for (std::size_t i = 0; ok && i < 4; ++i) {
        try {
          q(static_cast<Eigen::Index>(i)) = m.second[i].as<double>();
        } catch (const YAML::Exception&) {
          ok = false;
        }
      }
      if (!ok || !q.allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
        errors.push_back(error_at(path, m.second, key, "expected a unit quaternion [w, x, y, z]"));
        continue;
      }
      c.mountings[sensor] = q;
    }
  } catch (const YAML::ParserException& e) {
    errors.push_back({path.string(), e.mark.line + 1, "", "YAML syntax: " + e.msg});
  } catch (const YAML::BadFile&) {
    errors.push_back({path.string(), 0, "", "cannot open file"});
  }
  if (!errors.empty()) throw ConfigErrors(std::move(errors));
  return c;
}

}  // namespace mocap::server
