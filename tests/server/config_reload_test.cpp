// SPDX-License-Identifier: MIT
#include "mocap/server/config_reload.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace mocap::server {
namespace {

ServerConfig config(const std::string& server, const std::string& segments) {
  return load_config_text("server: { " + server + " }\nskeleton:\n  segments:\n" + segments, "inline");
}

const std::string kTwo =
    "    - { name: pelvis, sensor: s1 }\n    - { name: thigh, sensor: s2, parent: pelvis }\n";

bool has(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const auto& l) { return l.find(text) != std::string::npos; });
}

TEST(PlanReload, SameFileChangesNothing) {
  const auto running = config("name: a", kTwo);
  const auto plan = plan_reload(running, config("name: a", kTwo));
  EXPECT_TRUE(plan.applied.empty());
  EXPECT_TRUE(plan.need_restart.empty());
}

TEST(PlanReload, ReloadableKeysAreAppliedTheOthersNeedARestart) {
  const auto running = config("name: a, log_level: info, stale_after_s: 0.5", kTwo);
  const auto loaded = config("name: b, log_level: debug, stale_after_s: 2, workers: 1", kTwo);
  const auto plan = plan_reload(running, loaded);
  EXPECT_EQ(plan.config.log_level, "debug");
  EXPECT_EQ(plan.config.stale_after_s, 2.0);
  EXPECT_EQ(plan.config.name, "a");
  EXPECT_TRUE(has(plan.applied, "server.log_level = debug (was info)"));
  EXPECT_TRUE(has(plan.applied, "server.stale_after_s = 2 (was 0.5)"));
  EXPECT_TRUE(has(plan.need_restart, "server.name = b (running a)"));
  EXPECT_FALSE(has(plan.applied, "server.name"));
  // The workers own their actors for the daemon's life.
  EXPECT_EQ(plan.config.workers, 0);
  EXPECT_TRUE(has(plan.need_restart, "server.workers = 1 (running 0)"));
}

TEST(PlanReload, FiltersOfAnotherSegmentListNeedARestart) {
  const auto running = config("name: a", kTwo);
  auto loaded = config("name: a", "    - { name: pelvis, sensor: s1, filter: { type: madgwick } }\n");
  const auto plan = plan_reload(running, loaded);
  EXPECT_TRUE(plan.applied.empty());
  EXPECT_EQ(filters::filter_name(plan.config.actors.front().skeleton.segments[0].filter),
            "robust_two_stage_ekf");
  EXPECT_TRUE(has(plan.need_restart,
                  "skeleton.segments.pelvis.filter.type = madgwick (running robust_two_stage_ekf)"));
  EXPECT_TRUE(has(plan.need_restart, "skeleton.segments.thigh.sensor absent"));
}

}  // namespace
}  // namespace mocap::server
