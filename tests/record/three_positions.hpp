// SPDX-License-Identifier: MIT
// Runs tests/record/bvh_positions.mjs (three.js's BVHLoader in node) on a BVH and returns what it computed:
// every joint's and End Site's world position at every frame, in the BVH's axes and units.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "child_process.hpp"

namespace mocap::test {

struct ThreePositions {
  std::size_t frames = 0;
  std::vector<std::string> joints;         ///< "pelvis", ..., "head.end" for an End Site
  std::vector<Eigen::Vector3d> positions;  ///< frames × joints, frame-major

  [[nodiscard]] const Eigen::Vector3d& at(std::size_t frame, std::size_t joint) const {
    return positions.at(frame * joints.size() + joint);
  }
  [[nodiscard]] std::size_t joint(const std::string& name) const {
    for (std::size_t i = 0; i < joints.size(); ++i) {
      if (joints[i] == name) return i;
    }
    ADD_FAILURE() << "three.js has no joint " << name;
    return 0;
  }
};

/// Parses `bvh` with three.js; fails the test (and returns nothing) when node or the loader complains.
inline std::optional<ThreePositions> three_positions(const std::filesystem::path& bvh) {
  setenv("MOCAP_THREE_NODE_MODULES", MOCAP_THREE_NODE_MODULES, 1);
  const auto json_path = std::filesystem::path(bvh).replace_extension(".three.json");
  const auto log = std::filesystem::path(bvh).replace_extension(".three.log");
  {
    // ChildProcess sends stdout and stderr to one file: run through sh to keep the JSON apart.
    ChildProcess node({"/bin/sh", "-c", std::string("exec \"$0\" \"$1\" \"$2\" > \"$3\""), MOCAP_NODE_EXE,
                       MOCAP_BVH_POSITIONS_JS, bvh.string(), json_path.string()},
                      log);
    const auto rc = node.wait(std::chrono::seconds(60));
    if (rc != 0) {
      ADD_FAILURE() << "three.js could not read " << bvh << " (exit " << rc.value_or(-1)
                    << "): " << node.output();
      return std::nullopt;
    }
  }
  std::ifstream in(json_path);
  const auto j = nlohmann::json::parse(in);
  ThreePositions out;
  out.frames = j.at("frames").get<std::size_t>();
  out.joints = j.at("joints").get<std::vector<std::string>>();
  for (const auto& p : j.at("positions")) out.positions.emplace_back(p.at(0), p.at(1), p.at(2));
  EXPECT_EQ(out.positions.size(), out.frames * out.joints.size());
  return out;
}

/// mocapd's skeleton frame F (x forward, y left, z up) in a BVH's axes: Y-up is X = left, Y = up,
/// Z = forward (docs/recording.md); written here from the documentation, not from the recorder's code.
inline Eigen::Vector3d in_bvh_axes(const Eigen::Vector3d& v_F, bool y_up) {
  return y_up ? Eigen::Vector3d(v_F.y(), v_F.z(), v_F.x()) : v_F;
}

}  // namespace mocap::test
