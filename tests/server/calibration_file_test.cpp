// SPDX-License-Identifier: MIT
// The calibration file: what is saved is what is loaded, the file is replaced in one step, and a broken
// file is reported by file, line and key.
#include "mocap/server/calibration_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "config_errors.hpp"
#include "quat_matchers.hpp"
#include "scratch_directory.hpp"

namespace mocap::server {
namespace {

namespace fs = std::filesystem;
using test::has_error;
using namespace std::string_literals;

/// A fresh directory per test, with helpers to write into it and list it.
class CalibrationFile : public test::ScratchDirectoryTest {
 protected:
  [[nodiscard]] fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  /// The errors load_calibration throws for `path` (none: ADD_FAILURE).
  static std::vector<ConfigError> errors_of(const fs::path& path) {
    auto errors = test::errors_of([&] { load_calibration(path); });
    if (errors.empty()) ADD_FAILURE() << path << " loaded without error";
    return errors;
  }

  /// The names in the test's directory.
  [[nodiscard]] std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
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
  EXPECT_EQ(listing(), std::vector<std::string>{"actor.calibration.yaml"});
}

TEST_F(CalibrationFile, MissingFileIsNoCalibration) {
  EXPECT_EQ(load_calibration(dir_ / "never_written.yaml"), std::nullopt);
}

struct BadFile {
  const char* name;
  std::string text;
  struct Error {
    int line;
    const char* key;
    const char* message_part;
  };
  std::vector<Error> errors;  ///< all of them
};

void PrintTo(const BadFile& c, std::ostream* out) { *out << c.name; }

class BadCalibrationFile : public CalibrationFile, public ::testing::WithParamInterface<BadFile> {};

TEST_P(BadCalibrationFile, EveryErrorAtItsLineAndKey) {
  const BadFile& want = GetParam();
  const fs::path path = write(std::string(want.name) + ".yaml", want.text);
  const auto errors = errors_of(path);
  for (const auto& e : want.errors)
    EXPECT_TRUE(has_error(errors, path.string(), e.line, e.key, e.message_part));
  EXPECT_EQ(errors.size(), want.errors.size());
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadCalibrationFile,
    ::testing::Values(
        BadFile{"not_unit_quaternions",
                "pose: npose\nheading_deg: 12.5\nmountings:\n  imu-01: [1, 0, 0, 0]\n  imu-02: [1, 1, 0, 0]\n"
                "  imu-03: [1, 0, 0]\n  imu-04: [1, zero, 0, 0]\n",
                {{5, "mountings.imu-02", "unit quaternion"},
                 {6, "mountings.imu-03", "four numbers"},
                 {7, "mountings.imu-04", "'zero' is not a number"}}},
        BadFile{"unknown_key",
                "pose: npose\nheading_deg: 0\ncolour: red\nmountings:\n  imu-01: [1, 0, 0, 0]\n",
                {{3, "colour", "unknown key"}}},
        BadFile{"bad_heading",
                "pose: npose\nmountings:\n  imu-01: [1, 0, 0, 0]\nheading_deg: north\n",
                {{4, "heading_deg", "'north' is not a number"}}},
        // Non-text and duplicate keys: each an error at its line, never a yaml-cpp exception.
        BadFile{
            "keys_not_text",
            "[pose]: npose\nheading_deg: 0\nmountings:\n  { imu: 1 }: [1, 0, 0, 0]\n  imu-02: [1, 0, 0, 0]\n",
            {{1, "", "a key must be text, not a list"},
             {4, "mountings", "a key must be text, not a mapping"},
             {1, "pose", "missing"}}},
        BadFile{"duplicate_keys",
                "pose: npose\nheading_deg: 0\nmountings:\n  imu-01: [1, 0, 0, 0]\n  imu-01: [0, 1, 0, 0]\n"
                "pose: tpose\n",
                {{5, "mountings.imu-01", "duplicate key"}, {6, "pose", "duplicate key"}}},
        BadFile{
            "binary_junk", "\x89PNG\r\n\x1a\n\0\0\0\rIHDR"s, {{1, "", "column 1: byte 0x89 is not UTF-8"}}},
        BadFile{"nul_byte",
                "pose: np\0se\nheading_deg: 0\nmountings: {}\n"s,
                {{1, "", "column 9: control character 0x00"}}},
        BadFile{"empty", "", {{1, "", "empty calibration file"}}},
        BadFile{
            "other_shapes",
            "pose: [npose]\nheading_deg: 1e6\nmountings:\n  imu-01: { w: 1 }\n  imu-02: [1, 0, 0, .nan]\n",
            {{1, "pose", "expected text, not a list"},
             {2, "heading_deg", "must be >= -360 and <= 360"},
             {4, "mountings.imu-01", "four numbers"},
             {5, "mountings.imu-02", "must be a finite number"}}},
        // Found by calibration_file_fuzz (tests/fuzz/corpus/calibration_file/regression_nel_escape.yaml):
        // yaml-cpp 0.7 decodes the escape \N (U+0085) to the single byte 0x85, not UTF-8. Accepted, it would
        // be saved as a file that does not load, and the calibration lost at the next start.
        BadFile{"nel_escape",
                "pose: \"\\u2028\"\nheading_deg: 360\nmountings: { segments\\ud8os: [1, 0, 0, 0], "
                "\"\\u4085x\": [1, 0, 0, 0], \"\\N00\": [-1, 0, 0, 0] }\n",
                {{3, "mountings", "a key '\\x8500' is not UTF-8 text"}}},
        BadFile{"nbsp_escape",
                "pose: \"a\\_b\"\nheading_deg: 0\nmountings: {}\n",
                {{1, "pose", "'a\\xa0b' is not UTF-8 text"}}}),
    [](const ::testing::TestParamInfo<BadFile>& p) { return std::string(p.param.name); });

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

// --- A corrupt or unreadable file is ConfigErrors naming it, never another exception --------------

// A directory opens like a file and throws "basic_filebuf::underflow" at the first read: the error must
// say what it is, so that mocapd starts uncalibrated instead of not at all.
TEST_F(CalibrationFile, DirectoryIsAnError) {
  const fs::path path = dir_ / "actor.calibration.yaml";
  fs::create_directory(path);
  EXPECT_TRUE(has_error(errors_of(path), path.string(), 0, "", "is a directory"));
}

// Read fails after open succeeds: /proc/self/mem at offset 0 is unmapped memory (EIO), for root too,
// whom permission bits do not stop.
TEST_F(CalibrationFile, UnreadableFileIsAnError) {
  const fs::path path = "/proc/self/mem";
  EXPECT_TRUE(has_error(errors_of(path), path.string(), 0, "",
                        "cannot read file: " + std::generic_category().message(EIO)));
}

TEST_F(CalibrationFile, FileAboveOneMebibyteIsAnError) {
  const fs::path path = write("big.yaml", "pose: npose\nheading_deg: 0\nmountings: {}\n#" +
                                              std::string(std::size_t{1} << 20, 'x') + "\n");
  EXPECT_TRUE(has_error(errors_of(path), path.string(), 0, "", "too big"));
}

// A path through a regular file names no file, like a missing one: nothing to load.
TEST_F(CalibrationFile, PathThroughAFileIsNoCalibration) {
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(load_calibration(dir_ / "file" / "actor.calibration.yaml"), std::nullopt);
}

// --- save_calibration: atomic, durable, never through a symlink, no leftovers ----------------------

/// What save_calibration throws for `path`; it must name the path (nothing thrown: ADD_FAILURE).
std::string save_error(const fs::path& path) {
  try {
    save_calibration(path, sample_calibration());
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "saved to " << path;
  return "";
}

std::string contents(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// For root, permission bits stop no write, so the read-only directory is /proc/self: no one can create
// a file there.
TEST_F(CalibrationFile, SaveIntoAReadOnlyDirectoryNamesThePathAndTheReason) {
  const std::string what = save_error("/proc/self/mocap_calibration_file_test.yaml");
  EXPECT_NE(what.find(std::generic_category().message(ENOENT)), std::string::npos) << what;
}

TEST_F(CalibrationFile, SaveThroughARegularFileNamesThePath) {
  const fs::path file = write("file", "untouched");
  save_error(file / "actor.calibration.yaml");
  EXPECT_EQ(listing(), std::vector<std::string>{"file"});
  EXPECT_EQ(contents(file), "untouched");
}

// The rename fails after the temporary file is written: it must not stay behind.
TEST_F(CalibrationFile, FailedSaveLeavesNoTemporaryFile) {
  const fs::path path = dir_ / "actor.calibration.yaml";
  fs::create_directory(path);
  const std::string what = save_error(path);
  EXPECT_NE(what.find(std::generic_category().message(EISDIR)), std::string::npos) << what;
  EXPECT_EQ(listing(), std::vector<std::string>{"actor.calibration.yaml"});
  EXPECT_TRUE(fs::is_directory(path));
}

// A symlink at the destination is replaced by the file; what it pointed to is never opened.
TEST_F(CalibrationFile, SymlinkAtTheDestinationIsReplacedNotWrittenThrough) {
  const fs::path target = write("precious.txt", "precious");
  const fs::path path = dir_ / "actor.calibration.yaml";
  fs::create_symlink(target, path);
  const Calibration saved = sample_calibration();
  save_calibration(path, saved);
  EXPECT_FALSE(fs::is_symlink(path));
  EXPECT_EQ(contents(target), "precious");
  const auto loaded = load_calibration(path);
  ASSERT_TRUE(loaded.has_value());
  expect_equal(*loaded, saved);
}

// PATH.tmp is the name an attacker would predict: a symlink planted there must not be written through
// (save_calibration creates its temporary file with O_EXCL under a name no one can guess).
TEST_F(CalibrationFile, SymlinkAtAPredictableTemporaryNameIsNotWrittenThrough) {
  const fs::path target = write("precious.txt", "precious");
  const fs::path path = dir_ / "actor.calibration.yaml";
  fs::create_symlink(target, path.string() + ".tmp");
  save_calibration(path, sample_calibration());
  EXPECT_EQ(contents(target), "precious");
  EXPECT_EQ(listing(), (std::vector<std::string>{"actor.calibration.yaml", "actor.calibration.yaml.tmp",
                                                 "precious.txt"}));
}

}  // namespace
}  // namespace mocap::server
