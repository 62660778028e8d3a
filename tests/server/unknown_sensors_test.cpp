// SPDX-License-Identifier: MIT
// Samples that reach no filter are counted in bounded memory, whatever arrives, and each new id is
// reported once, in a log that stays bounded however long a flood lasts.
#include "mocap/server/unknown_sensors.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "mocap/text/names.hpp"

namespace mocap::server {
namespace {

using std::chrono::seconds;
const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);

TEST(UnknownSensors, CountsEverySampleAndReportsEachIdOnce) {
  UnknownSensors unknown;
  unknown.record("ghost");
  unknown.record("ghost");
  unknown.record("imu-99");
  const auto news = unknown.take_news(t0);
  ASSERT_EQ(news.size(), 2u);
  EXPECT_NE(news[0].find("'ghost'"), std::string::npos);
  unknown.record("ghost");
  EXPECT_TRUE(unknown.take_news(t0).empty());
  const auto c = unknown.counts();
  EXPECT_EQ(c.samples, 4u);
  EXPECT_EQ(c.last, "ghost");
  EXPECT_EQ(c.forgotten, 0u);
}

TEST(UnknownSensors, AFloodOfIdsStaysBoundedAndCountsWhatWasForgotten) {
  UnknownSensors unknown(8);
  for (int i = 0; i < 10'000; ++i) unknown.record("flood-" + std::to_string(i));
  const auto c = unknown.counts();
  EXPECT_EQ(c.samples, 10'000u);
  EXPECT_EQ(c.forgotten, 10'000u - 8u);
  EXPECT_LE(unknown.take_news(t0).size(), 8u);
  EXPECT_EQ(unknown.take_news(t0 + seconds(60)).size(), 1u) << "the minute's summary of what was left out";
  // The table holds the 8 newest: the newest is not reported again, the first one is (it was forgotten).
  unknown.record("flood-9999");
  unknown.record("flood-0");
  const auto news = unknown.take_news(t0 + seconds(61));
  ASSERT_EQ(news.size(), 1u);
  EXPECT_NE(news[0].find("flood-0'"), std::string::npos);
}

TEST(UnknownSensors, InvalidIdsAreCountedAndShownEscapedOnceAMinute) {
  UnknownSensors unknown;
  const std::string bad = "\xff\xfe\x1b[31m";
  for (int i = 0; i < 5; ++i) unknown.record_invalid(bad, "not UTF-8 at byte 0");
  const auto news = unknown.take_news(t0);
  ASSERT_EQ(news.size(), 1u);
  EXPECT_NE(news[0].find("\\xff\\xfe\\x1b[31m"), std::string::npos) << news[0];
  EXPECT_EQ(news[0].find('\x1b'), std::string::npos) << "no raw escape reaches a terminal";
  EXPECT_EQ(unknown.counts().invalid, 5u);
  unknown.record_invalid(bad, "again");
  EXPECT_TRUE(unknown.take_news(t0).empty()) << "one invalid id a minute";
  const auto later = unknown.take_news(t0 + seconds(60));
  ASSERT_EQ(later.size(), 1u);
  EXPECT_NE(later[0].find("0 more unknown sensor ids and 5 more invalid samples"), std::string::npos)
      << later[0];
}

// A flood of ids that never ends (each turn of the ingest loop brings new ones, and the table forgets
// the old ones to make room) logs at most `capacity` ids and one invalid id a minute, however many
// turns it spans, and then says in one line how much it left out.
TEST(UnknownSensors, AFloodThatOutlastsManyTurnsLogsAtMostCapacityLinesAMinute) {
  UnknownSensors unknown(8);
  std::size_t lines = 0;
  int id = 0;
  for (int turn = 0; turn < 600; ++turn) {  // one turn every 100 ms for 60 s
    for (int k = 0; k < 20; ++k) unknown.record("flood-" + std::to_string(id++));
    unknown.record_invalid("\xff", "not UTF-8 at byte 0");
    lines += unknown.take_news(t0 + turn * std::chrono::milliseconds(100)).size();
  }
  EXPECT_EQ(lines, 8u + 1u) << "8 ids and the first invalid id in the first minute";
  const auto summary = unknown.take_news(t0 + seconds(60));
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_NE(summary[0].find("11992 more unknown sensor ids and 599 more invalid samples"), std::string::npos)
      << summary[0];
  // The next minute starts with a fresh budget.
  unknown.record("late-ghost");
  const auto next = unknown.take_news(t0 + seconds(61));
  ASSERT_EQ(next.size(), 1u);
  EXPECT_NE(next[0].find("'late-ghost'"), std::string::npos);
  EXPECT_TRUE(unknown.take_news(t0 + seconds(200)).empty()) << "nothing left out: no summary";
}

// Fast DDS's receive threads and the ingest thread record at once.
TEST(UnknownSensors, ConcurrentRecordsAreAllCounted) {
  UnknownSensors unknown(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&unknown, t] {
      for (int i = 0; i < 5000; ++i) unknown.record("t" + std::to_string(t) + "-" + std::to_string(i % 7));
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(unknown.counts().samples, 20'000u);
}

TEST(Names, ValidNamesPassAndEveryKindOfBadOneIsNamed) {
  EXPECT_FALSE(text::name_problem("imu-07", 64));
  EXPECT_FALSE(text::name_problem("Ümit's thigh", 64));
  EXPECT_EQ(text::name_problem("", 64), "empty");
  EXPECT_FALSE(text::name_problem(std::string(63, 'a'), 64));
  EXPECT_TRUE(text::name_problem(std::string(64, 'a'), 64)) << "as long as the bound: may have been cut";
  EXPECT_TRUE(text::name_problem("\xff\xfe", 64));
  EXPECT_TRUE(text::name_problem("tab\there", 64));
  EXPECT_TRUE(text::name_problem(std::string("nul\0x", 5), 64));
  EXPECT_TRUE(text::name_problem("c1\xc2\x85", 64)) << "U+0085, a C1 control";
}

TEST(Names, EscapedTextIsSafeForTerminalsLogsAndJson) {
  EXPECT_EQ(text::escaped("imu-07"), "imu-07");
  EXPECT_EQ(text::escaped("Ümit"), "Ümit");
  EXPECT_EQ(text::escaped("a\"b\\c"), "a\"b\\\\c");
  EXPECT_EQ(text::escaped("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(text::escaped("\x1b[2J\r\n"), "\\x1b[2J\\x0d\\x0a");
  EXPECT_EQ(text::escaped("c1\xc2\x85"), "c1\\xc2\\x85");
  EXPECT_EQ(text::escaped(std::string(300, 'x'), 10), std::string(10, 'x') + "...");
}

}  // namespace
}  // namespace mocap::server
