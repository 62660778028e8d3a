// SPDX-License-Identifier: MIT
// The calibration file: what is saved is what is loaded, the file is replaced in one step, and a broken
// file is reported by file, line and key.
#include "mocap/server/calibration_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "quat_matchers.hpp"

namespace mocap::server {
namespace {

namespace fs = std::filesystem;

/// A fresh directory per test, removed afterwards.
class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("mocap_calibration_file_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  [[nodiscard]] fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  /// The errors load_calibration throws for `path` (none: ADD_FAILURE).
  static std::vector<ConfigError> errors_of(const fs::path& path) {
    try {
      load_calibration(path);
    } catch (const ConfigErrors& e) {
      EXPECT_FALSE(e.errors().empty());
      return e.errors();
    }
    ADD_FAILURE() << path << " loaded without error";
    return {};
  }

  /// One of `errors` is at `line` with `key`, and its text is "FILE:LINE: KEY: message".
  static void expect_error(const std::vector<ConfigError>& errors, const fs::path& path, int line,
                           const std::string& key) {
    std::string all;
    for (const auto& e : errors) {
      all += e.text() + "\n";
      if (e.line == line && e.key == key) {
        EXPECT_EQ(e.file, path.string());
        const std::string prefix =
            path.string() + ":" + std::to_string(line) + ": " + (key.empty() ? "" : key + ": ");
        EXPECT_EQ(e.text().rfind(prefix, 0), 0u) << e.text();
        EXPECT_FALSE(e.message.empty());
        return;
      }
    }
    ADD_FAILURE() << "no error at line " << line << " key '" << key << "'; got:\n" << all;
  }

  fs::path dir_;
};

Calibration sample_calibration() {
  Calibration c;
  c.pose = "tpose";
  c.heading_rad = -2.4710133701214335;
  const std::vector<std::string> ids = {"imu-01",          "left \"wrist\"", "bus:3:addr:0x28", "back\\slash",
                                        "# not a comment", "- dash",         "ünïcode"};
  const auto q = test::random_unit_quats(ids.size(), 51);
  for (std::size_t i = 0; i < ids.size(); ++i) c.mountings[ids[i]] = q[i];
  return c;
}

void expect_equal(const Calibration& a, const Calibration& b) {
  EXPECT_EQ(a.pose, b.pose);
  EXPECT_NEAR(a.heading_rad, b.heading_rad, 1e-15);
  ASSERT_EQ(a.mountings.size(), b.mountings.size());
  for (const auto& [id, q] : b.mountings) {
    const auto it = a.mountings.find(id);
    ASSERT_NE(it, a.mountings.end()) << "sensor id " << id << " lost";
    for (Eigen::Index k = 0; k < 4; ++k) EXPECT_NEAR(it->second(k), q(k), 1e-15) << id << " component " << k;
  }
}

TEST_F(CalibrationFile, RoundTripKeepsEveryValue) {
  const Calibration saved = sample_calibration();
  const fs::path path = dir_ / "nested" / "deeper" / "actor.calibration.yaml";  // directories are created
  save_calibration(path, saved);
  const auto loaded = load_calibration(path);
  ASSERT_TRUE(loaded.has_value());
  expect_equal(*loaded, saved);
}

// Whatever mocapd writes it must read back: a line break in a sensor id (a YAML string may hold one) or
// in the pose name must survive, not break the file or fold into a space.
TEST_F(CalibrationFile, RoundTripKeepsLineBreaksInIdsAndPose) {
  const fs::path path = dir_ / "breaks.yaml";
  Calibration id_break;
  id_break.pose = "npose";
  id_break.mountings["line\nbreak"] = test::random_unit_quats(1, 54).front();
  save_calibration(path, id_break);
  try {
    const auto loaded = load_calibration(path);
    ASSERT_TRUE(loaded.has_value());
    expect_equal(*loaded, id_break);
  } catch (const ConfigErrors& e) {
    ADD_FAILURE() << "the file save_calibration wrote does not load: " << e.what();
  }
  Calibration pose_break;
  pose_break.pose = "two\nlines";
  pose_break.mountings["s"] = test::random_unit_quats(1, 55).front();
  save_calibration(path, pose_break);
  const auto loaded = load_calibration(path);
  ASSERT_TRUE(loaded.has_value());
  expect_equal(*loaded, pose_break);
}

TEST_F(CalibrationFile, HeadingsRoundTripOverTheCircle) {
  const fs::path path = dir_ / "h.yaml";
  for (const double h : {0.0, 1e-300, -std::numbers::pi, std::numbers::pi, 0.1, 3.0}) {
    Calibration c;
    c.pose = "npose";
    c.heading_rad = h;
    c.mountings["s"] = test::random_unit_quats(1, 52).front();
    save_calibration(path, c);
    const auto loaded = load_calibration(path);
    ASSERT_TRUE(loaded.has_value());
    expect_equal(*loaded, c);
  }
}

TEST_F(CalibrationFile, SaveReplacesTheFileAndLeavesNoTemporary) {
  const fs::path path = dir_ / "actor.calibration.yaml";
  Calibration first = sample_calibration();
  save_calibration(path, first);
  Calibration second;
  second.pose = "npose";
  second.heading_rad = 0.5;
  second.mountings["only"] = test::random_unit_quats(1, 53).front();
  save_calibration(path, second);
  const auto loaded = load_calibration(path);
  ASSERT_TRUE(loaded.has_value());
  expect_equal(*loaded, second);  // replaced, not merged
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"actor.calibration.yaml"});
}

TEST_F(CalibrationFile, MissingFileIsNoCalibration) {
  EXPECT_EQ(load_calibration(dir_ / "never_written.yaml"), std::nullopt);
}

TEST_F(CalibrationFile, NotAUnitQuaternionIsReportedAtItsLine) {
  const fs::path path = write("bad_quat.yaml",
                              "pose: npose\n"
                              "heading_deg: 12.5\n"
                              "mountings:\n"
                              "  imu-01: [1, 0, 0, 0]\n"
                              "  imu-02: [1, 1, 0, 0]\n"
                              "  imu-03: [1, 0, 0]\n"
                              "  imu-04: [1, zero, 0, 0]\n");
  const auto errors = errors_of(path);
  expect_error(errors, path, 5, "mountings.imu-02");
  expect_error(errors, path, 6, "mountings.imu-03");
  expect_error(errors, path, 7, "mountings.imu-04");
  EXPECT_EQ(errors.size(), 3u);
}

TEST_F(CalibrationFile, UnknownKeyIsReportedAtItsLine) {
  const fs::path path = write("unknown_key.yaml",
                              "pose: npose\n"
                              "heading_deg: 0\n"
                              "colour: red\n"
                              "mountings:\n"
                              "  imu-01: [1, 0, 0, 0]\n");
  const auto errors = errors_of(path);
  expect_error(errors, path, 3, "colour");
  EXPECT_EQ(errors.size(), 1u);
}

TEST_F(CalibrationFile, BadHeadingIsReportedAtItsLine) {
  const fs::path path = write("bad_heading.yaml",
                              "pose: npose\n"
                              "mountings:\n"
                              "  imu-01: [1, 0, 0, 0]\n"
                              "heading_deg: north\n");
  expect_error(errors_of(path), path, 4, "heading_deg");
}

TEST_F(CalibrationFile, YamlSyntaxErrorIsReportedAtItsLine) {
  const fs::path path = write("syntax.yaml",
                              "pose: npose\n"
                              "heading_deg: 0\n"
                              "mountings:\n"
                              "  imu-01: [1, 0, 0, 0\n");
  const auto errors = errors_of(path);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].file, path.string());
  EXPECT_GE(errors[0].line, 4);  // yaml-cpp notices the unclosed list at its line or at the end of input
  EXPECT_LE(errors[0].line, 5);
  EXPECT_EQ(errors[0].text().rfind(path.string() + ":" + std::to_string(errors[0].line) + ": ", 0), 0u)
      << errors[0].text();
  EXPECT_NE(errors[0].message.find("YAML"), std::string::npos) << errors[0].message;
}

}  // namespace
}  // namespace mocap::server
