// SPDX-License-Identifier: MIT
// mocap-sim's ground truth files, as the DDS chain tests read them: <truth>.csv (t,segment,qw,qx,qy,qz,
// px,py,pz per tick and segment) and its sidecar <truth>.mounting.csv (sensor,segment,qw,qx,qy,qz).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "mocap/filters/conventions.hpp"

namespace mocap::test {

struct TruthPose {
  filters::Quat q_SegToE;
  Eigen::Vector3d p_E;
};

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) out.push_back(field);
  return out;
}

/// segment → its pose at every tick, in tick order.
inline std::map<std::string, std::vector<TruthPose>> read_truth(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::vector<TruthPose>> out;
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    out[f.at(1)].push_back(
        {filters::Quat(std::stod(f.at(2)), std::stod(f.at(3)), std::stod(f.at(4)), std::stod(f.at(5))),
         Eigen::Vector3d(std::stod(f.at(6)), std::stod(f.at(7)), std::stod(f.at(8)))});
  }
  return out;
}

/// segment → q_StoSeg.
inline std::map<std::string, filters::Quat> read_mountings(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, filters::Quat> out;
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    out[f.at(1)] =
        filters::Quat(std::stod(f.at(2)), std::stod(f.at(3)), std::stod(f.at(4)), std::stod(f.at(5)));
  }
  return out;
}

}  // namespace mocap::test
