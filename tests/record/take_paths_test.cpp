// SPDX-License-Identifier: MIT
// Take names come from the network: none may leave the output folder or replace an earlier take.
#include "mocap/record/take_paths.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "mocap/record/record_file.hpp"

namespace mocap::record {
namespace {

TEST(TakePaths, NamesThatCannotLeaveTheFolder) {
  for (const char* good : {"walk", "take-01", "Sprung über den Bach", "a.b", "x..y"}) {
    EXPECT_EQ(file_name_problem(good), std::nullopt) << good;
  }
  for (const char* bad : {"", ".", "..", "../etc", "a/b", "/abs", "a\\b", ".hidden", "tab\there"}) {
    EXPECT_NE(file_name_problem(bad), std::nullopt) << bad;
  }
  EXPECT_NE(file_name_problem(std::string(64, 'x')), std::nullopt);  // may have been cut on the wire
  EXPECT_NE(file_name_problem("\xff\xfe"), std::nullopt);            // not UTF-8
}

TEST(TakePaths, ATakeRecordedTwiceKeepsBoth) {
  const auto dir = std::filesystem::temp_directory_path() / ("mocap-take-paths-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const auto first = take_files(dir, "walk", "actor1");
  EXPECT_EQ(first.csv, dir / "walk" / "actor1.csv");
  EXPECT_EQ(first.bvh, dir / "walk" / "actor1.bvh");
  EXPECT_TRUE(std::filesystem::is_directory(dir / "walk"));
  std::ofstream(first.bvh) << "taken\n";  // either file taken moves both on
  const auto second = take_files(dir, "walk", "actor1");
  EXPECT_EQ(second.csv, dir / "walk" / "actor1-2.csv");
  EXPECT_EQ(second.bvh, dir / "walk" / "actor1-2.bvh");
  std::filesystem::remove_all(dir);
}

TEST(TakePaths, UncreatableFolderIsARecordError) {
  EXPECT_THROW((void)take_files("/proc/no-such", "walk", "actor1"), RecordError);
}

}  // namespace
}  // namespace mocap::record
