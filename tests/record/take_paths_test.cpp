// SPDX-License-Identifier: MIT
// Take names come from the network: none may leave the output folder or replace an earlier take.
#include "mocap/record/take_paths.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <thread>
#include <vector>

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

// Two recorders started by one record command pick their files at the same instant: each must get its own
// (the loser of an exists()-then-create race failed its take with "File exists").
TEST(TakePaths, RecordersStartingAtOnceNeverShareAFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("mocap-take-race-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  constexpr int kRecorders = 8;
  for (int round = 0; round < 20; ++round) {
    const std::string take = "take" + std::to_string(round);
    std::vector<std::filesystem::path> got(kRecorders);
    std::atomic<int> ready{0};
    std::vector<std::thread> recorders;
    for (int i = 0; i < kRecorders; ++i) {
      recorders.emplace_back([&, i] {
        ++ready;
        while (ready.load() < kRecorders) {
        }
        got[static_cast<std::size_t>(i)] = take_files(dir, take, "actor1").csv;
      });
    }
    for (auto& t : recorders) t.join();
    std::sort(got.begin(), got.end());
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end())
        << "two recorders got one file in " << take;
    EXPECT_TRUE(std::filesystem::exists(got.front())) << "the claimed file exists at once";
  }
  std::filesystem::remove_all(dir);
}

TEST(TakePaths, UncreatableFolderIsARecordError) {
  EXPECT_THROW((void)take_files("/proc/no-such", "walk", "actor1"), RecordError);
}

}  // namespace
}  // namespace mocap::record
