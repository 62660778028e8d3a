// SPDX-License-Identifier: MIT
// Several actors in one configuration: `actors:` inline or from included files, each with its own
// calibration file; one top-level `skeleton:` stays one actor; every mistake across actors located.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "config_errors.hpp"
#include "mocap/filters/orientation_filter.hpp"
#include "mocap/server/config.hpp"
#include "mocap/server/config_reload.hpp"
#include "scratch_directory.hpp"

namespace mocap::server {
namespace {

using test::errors_of;
using test::has_error;

class ActorsConfig : public test::ScratchDirectoryTest {
 protected:
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path;
  }
};

constexpr const char* kTwoInline = R"(server: { name: studio }
filter: { type: robust_two_stage_ekf, init_time: 2 }
actors:
  - skeleton:
      name: alice
      segments:
        - { name: pelvis, sensor: a1 }
        - { name: thigh, sensor: a2, parent: pelvis, length: 0.4, direction: down }
    calibration: { hinges: { thigh: [0, 1, 0] } }
  - skeleton:
      name: bob
      segments:
        - { name: pelvis, sensor: b1, filter: { init_time: 1 } }
)";

TEST_F(ActorsConfig, InlineActorsEachHaveTheirSkeletonCalibrationAndFile) {
  const ServerConfig c = load_config_text(kTwoInline, "two.yaml");
  ASSERT_EQ(c.actors.size(), 2u);
  EXPECT_EQ(c.actors[0].skeleton.name, "alice");
  ASSERT_EQ(c.actors[0].skeleton.segments.size(), 2u);
  EXPECT_EQ(c.actors[0].skeleton.segments[1].sensor, "a2");
  ASSERT_EQ(c.actors[0].calibration.hinges.size(), 1u);
  EXPECT_TRUE(c.actors[1].calibration.hinges.empty());
  EXPECT_EQ(c.actors[1].skeleton.name, "bob");
  // The top-level filter is every actor's default; a segment's override is its own.
  EXPECT_EQ(filters::list_params(c.actors[0].skeleton.segments[0].filter), filters::list_params(c.filter));
  const auto bobs = filters::list_params(c.actors[1].skeleton.segments[0].filter);
  EXPECT_NE(std::find(bobs.begin(), bobs.end(), std::pair<std::string, std::string>{"init_time", "1"}),
            bobs.end());
  // Several actors: one calibration file each, named after the actor.
  EXPECT_EQ(calibration_path(c, c.actors[0]).filename(), "studio.alice.calibration.yaml");
  EXPECT_EQ(calibration_path(c, c.actors[1]).filename(), "studio.bob.calibration.yaml");
  std::string error;
  EXPECT_EQ(find_actor(c, "bob", error), &c.actors[1]);
  EXPECT_EQ(find_actor(c, "", error), nullptr);
  EXPECT_EQ(error, "two.yaml has 2 actors: name one (alice, bob)");
  EXPECT_EQ(find_actor(c, "carol", error), nullptr);
  EXPECT_EQ(error, "two.yaml has no actor 'carol' (it has alice, bob)");
}

TEST_F(ActorsConfig, OneSkeletonIsOneActorWithTheFileOfBefore) {
  const ServerConfig c = load_config_text(
      "server: { name: solo }\nskeleton: { segments: [{ name: p, sensor: s }] }\n", "solo.yaml");
  ASSERT_EQ(c.actors.size(), 1u);
  EXPECT_EQ(c.actors[0].skeleton.name, "actor");
  EXPECT_EQ(calibration_path(c, c.actors[0]).filename(), "solo.calibration.yaml");
  std::string error;
  EXPECT_EQ(find_actor(c, "", error), &c.actors[0]);
}

TEST_F(ActorsConfig, IncludedActorsAreReadRelativeToTheIncludingFile) {
  write("actors/alice.yaml", R"(skeleton:
  name: alice
  segments: [{ name: pelvis, sensor: a1 }]
calibration: { file: alice.cal.yaml, hold_s: 2 }
)");
  const auto top = write("studio.yaml", R"(actors:
  - include: actors/alice.yaml
  - skeleton: { name: bob, segments: [{ name: pelvis, sensor: b1 }] }
)");
  const ServerConfig c = load_config(top);
  ASSERT_EQ(c.actors.size(), 2u);
  EXPECT_EQ(c.actors[0].skeleton.name, "alice");
  EXPECT_EQ(c.actors[0].calibration.hold_s, 2.0);
  // calibration.file is relative to the file that names it.
  EXPECT_EQ(std::filesystem::weakly_canonical(calibration_path(c, c.actors[0])),
            std::filesystem::weakly_canonical(dir_ / "actors" / "alice.cal.yaml"));
  EXPECT_EQ(c.actors[1].skeleton.name, "bob");
}

TEST_F(ActorsConfig, AnIncludedFilesMistakesNameItsLines) {
  const auto alice =
      write("alice.yaml", "skeleton:\n  name: alice\n  segments: [{ name: pelvis }]\nactors: []\n");
  const auto top = write("studio.yaml", "actors:\n  - include: alice.yaml\n  - include: nobody.yaml\n");
  const auto errors = errors_of([&] { load_config(top); });
  EXPECT_TRUE(has_error(errors, alice.string(), 3, "skeleton.segments[0].sensor", "missing"));
  EXPECT_TRUE(has_error(errors, alice.string(), 4, "actors", "unknown key"));  // includes include nothing
  bool missing = false;
  for (const auto& e : errors) missing = missing || e.text().find("nobody.yaml") != std::string::npos;
  EXPECT_TRUE(missing) << "the missing file is named";
}

TEST_F(ActorsConfig, NamesSensorsAndFilesAreUniqueAcrossActors) {
  const auto errors = errors_of([] {
    load_config_text(R"(actors:
  - skeleton: { name: alice, segments: [{ name: p, sensor: s1 }] }
    calibration: { file: /tmp/same.yaml }
  - skeleton: { name: alice, segments: [{ name: p, sensor: s2 }] }
  - skeleton: { name: bob, segments: [{ name: p, sensor: s1 }] }
    calibration: { file: /tmp/same.yaml }
)",
                     "dup.yaml");
  });
  EXPECT_TRUE(
      has_error(errors, "dup.yaml", 4, "actors[1].skeleton", "actor name 'alice' is taken by actors[0]"));
  EXPECT_TRUE(has_error(errors, "dup.yaml", 5, "actors[2].skeleton",
                        "sensor 's1' of segment 'p' belongs to actor 'alice' already"));
  EXPECT_TRUE(has_error(errors, "dup.yaml", 6, "actors[2].calibration",
                        "calibration file '/tmp/same.yaml' is already the file of actor 'alice'"));
}

TEST_F(ActorsConfig, ActorsExcludeTheTopLevelSkeletonAndNeedOne) {
  const auto both = errors_of([] {
    load_config_text(
        "skeleton: { segments: [{ name: p, sensor: s }] }\ncalibration: {}\nactors:\n"
        "  - skeleton: { segments: [{ name: p, sensor: t }] }\n",
        "both.yaml");
  });
  EXPECT_TRUE(has_error(both, "both.yaml", 1, "skeleton", "each actor has its own"));
  EXPECT_TRUE(has_error(both, "both.yaml", 2, "calibration", "each actor has its own"));
  const auto empty = errors_of([] { load_config_text("actors: []\n", "empty.yaml"); });
  EXPECT_TRUE(has_error(empty, "empty.yaml", 1, "actors", "non-empty list"));
  const auto missing = errors_of([] { load_config_text("actors:\n  - calibration: {}\n", "none.yaml"); });
  EXPECT_TRUE(has_error(missing, "none.yaml", 2, "actors[0].skeleton", "missing"));
}

// What a SkeletonFrame and a ServerStatus carry bounds what a configuration may hold: refused at load, not
// failed writes later.
TEST_F(ActorsConfig, NoMoreActorsSegmentsOrSensorsThanTheWireCarries) {
  std::string segments = "skeleton:\n  segments:\n";
  for (std::size_t i = 0; i <= kMaxSegmentsPerActor; ++i) {
    segments += "    - { name: s" + std::to_string(i) + ", sensor: i" + std::to_string(i) + " }\n";
  }
  EXPECT_TRUE(has_error(errors_of([&] { load_config_text(segments, "long.yaml"); }), "long.yaml", 3,
                        "skeleton.segments", "129 segments: an actor has at most 128"));
  std::string actors = "actors:\n";
  for (std::size_t i = 0; i <= kMaxActors; ++i) {
    const std::string n = std::to_string(i);
    actors += "  - skeleton: { name: a" + n + ", segments: [{ name: p, sensor: s" + n + " }] }\n";
  }
  EXPECT_TRUE(has_error(errors_of([&] { load_config_text(actors, "crowd.yaml"); }), "crowd.yaml", 2, "actors",
                        "33 actors: a daemon has at most 32"));
  std::string sensors = "actors:\n";
  for (std::size_t a = 0; a < 9; ++a) {
    sensors += "  - skeleton:\n      name: a" + std::to_string(a) + "\n      segments:\n";
    for (std::size_t i = 0; i < 120; ++i) {
      const std::string id = std::to_string(a) + "-" + std::to_string(i);
      sensors += "        - { name: s" + std::to_string(i) + ", sensor: i" + id + " }\n";
    }
  }
  const auto many = errors_of([&] { load_config_text(sensors, "many.yaml"); });
  ASSERT_EQ(many.size(), 1u);
  EXPECT_NE(many[0].text().find("1080 sensors in all actors: a daemon has at most 1024"), std::string::npos)
      << many[0].text();
}

// One actor: its ingest thread filters (a worker would only add a hand-off); several: two workers at most,
// the cores mocapd is sized for; a written value stands, also above the actors.
TEST_F(ActorsConfig, WorkersDefaultToNoneForOneActorAndTwoForSeveral) {
  const std::string one = "skeleton:\n  segments:\n    - { name: pelvis, sensor: s1 }\n";
  EXPECT_EQ(load_config_text(one, "one.yaml").workers, 0);
  EXPECT_EQ(load_config_text(kTwoInline, "two.yaml").workers, 2);
  std::string three = kTwoInline;
  three += "  - skeleton:\n      name: carol\n      segments:\n        - { name: pelvis, sensor: c1 }\n";
  EXPECT_EQ(load_config_text(three, "three.yaml").workers, 2);
  std::string none = kTwoInline;
  none.replace(none.find(" }"), 2, ", workers: 0 }");
  EXPECT_EQ(load_config_text(none, "w0.yaml").workers, 0);
  EXPECT_EQ(load_config_text("server: { workers: 3 }\n" + one, "w3.yaml").workers, 3);
  const auto lines = describe_config(load_config_text(kTwoInline, "two.yaml"));
  EXPECT_NE(std::find(lines.begin(), lines.end(), "server.workers = 2"), lines.end());
}

TEST_F(ActorsConfig, ThePrintoutNamesEachActorsKeys) {
  const ServerConfig c = load_config_text(kTwoInline, "two.yaml");
  const auto lines = describe_config(c);
  const auto has = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  EXPECT_TRUE(has("actors[0].skeleton.name = alice"));
  EXPECT_TRUE(has("actors[1].skeleton.segments.pelvis.sensor = b1"));
  EXPECT_TRUE(has("actors[0].calibration.hinges.thigh = [0,1,0]"));
}

TEST_F(ActorsConfig, AReloadTakesEachActorsFilterParameters) {
  ServerConfig running = load_config_text(kTwoInline, "two.yaml");
  std::string text = kTwoInline;
  text.replace(text.find("init_time: 1"), 12, "init_time: 4");
  const auto plan = plan_reload(running, load_config_text(text, "two.yaml"));
  EXPECT_TRUE(plan.need_restart.empty());
  ASSERT_EQ(plan.applied.size(), 1u);
  EXPECT_EQ(plan.applied[0], "actors[1].skeleton.segments.pelvis.filter.init_time = 4 (was 1)");
}

}  // namespace
}  // namespace mocap::server
