// SPDX-License-Identifier: MIT
// What a mocapd announces in discovery, read back as hostile text, and which of two daemons on one domain
// and partition must refuse to start.
#include "mocap/server/daemon_announcement.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace mocap::server {
namespace {

DaemonAnnouncement daemon_of(std::string server, std::vector<std::string> actors, std::int64_t started_ms,
                             bool exclusive = false, std::string partition = {}) {
  return {std::move(server), std::move(partition), exclusive, started_ms, "host-a", 4242, std::move(actors)};
}

TEST(DaemonAnnouncement, ReadsBackWhatItWrites) {
  const auto a = daemon_of("mocapd-a", {"actor1", "actor, two"}, 1'766'000'000'123, true, "studio-b");
  const auto text = announcement_text(a);
  EXPECT_EQ(
      text,
      "mocapd\nserver=mocapd-a\npartition=studio-b\nexclusive=1\nstarted_ms=1766000000123\nhost=host-a\n"
      "pid=4242\nactor=actor1\nactor=actor, two");
  const auto back = parse_announcement(text);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->server, a.server);
  EXPECT_EQ(back->partition, a.partition);
  EXPECT_TRUE(back->exclusive);
  EXPECT_EQ(back->started_ms, a.started_ms);
  EXPECT_EQ(back->host, a.host);
  EXPECT_EQ(back->pid, a.pid);
  EXPECT_EQ(back->actors, a.actors);
}

TEST(DaemonAnnouncement, OtherUserDataAndMalformedOnesAreNotADaemon) {
  for (const std::string& text : std::vector<std::string>{
           "", "mocapd", "ros2 node", "mocapd-x\nserver=a", "mocapd\nserver=", "mocapd\nserver=a\npid=12x",
           "mocapd\nserver=a\nexclusive=yes", "mocapd\nserver=a\nnoequals", "mocapd\nserver=a\xff",
           "mocapd\nserver=" + std::string(64, 'n'),
           "mocapd\nserver=a\nactor=", "mocapd\nserver=a\nhost=h\x01"}) {
    EXPECT_EQ(parse_announcement(text), std::nullopt) << text;
  }
  // A key of a later version is ignored.
  EXPECT_TRUE(parse_announcement("mocapd\nserver=a\ncolour=blue").has_value());
}

TEST(DaemonAnnouncement, TheLaterOfTwoDaemonsOfOneServerNameRefuses) {
  const auto first = daemon_of("mocapd", {"actor1"}, 1000);
  auto second = daemon_of("mocapd", {"actor1"}, 2000);
  second.pid = 77;
  const auto problem = duplicate_problem(second, first);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(
      *problem,
      "another mocapd 'mocapd' (process 4242 on host 'host-a') already serves 'mocapd' on this domain and "
      "partition: stop it first, or give this one its own server.name");
  EXPECT_EQ(duplicate_problem(first, second), std::nullopt);
  // In the same millisecond, host and process decide, and exactly one of the two refuses.
  second.started_ms = 1000;
  EXPECT_NE(duplicate_problem(second, first).has_value(), duplicate_problem(first, second).has_value());
  // Even a hot standby pair must not share a name: their statuses share a key.
  EXPECT_TRUE(duplicate_problem(daemon_of("mocapd", {"actor1"}, 2000, true),
                                daemon_of("mocapd", {"actor1"}, 1000, true))
                  .has_value());
}

TEST(DaemonAnnouncement, AnActorOfTwoDaemonsIsRefusedUnlessTheyAreAHotStandbyPair) {
  const auto problem = duplicate_problem(daemon_of("mocapd-b", {"actor2", "actor1"}, 2000),
                                         daemon_of("mocapd-a", {"actor1"}, 1000));
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->find("already publishes actor 'actor1'"), std::string::npos) << *problem;
  EXPECT_EQ(duplicate_problem(daemon_of("mocapd-b", {"actor1"}, 2000, true),
                              daemon_of("mocapd-a", {"actor1"}, 1000, true)),
            std::nullopt);
  EXPECT_TRUE(duplicate_problem(daemon_of("mocapd-b", {"actor1"}, 2000, true),
                                daemon_of("mocapd-a", {"actor1"}, 1000, false))
                  .has_value());
  EXPECT_EQ(
      duplicate_problem(daemon_of("mocapd-b", {"actor2"}, 2000), daemon_of("mocapd-a", {"actor1"}, 1000)),
      std::nullopt);
}

TEST(DaemonAnnouncement, DaemonsOfOtherPartitionsMayShareEverything) {
  EXPECT_EQ(duplicate_problem(daemon_of("mocapd", {"actor1"}, 2000, false, "studio-a"),
                              daemon_of("mocapd", {"actor1"}, 1000, false, "studio-b")),
            std::nullopt);
  EXPECT_TRUE(duplicate_problem(daemon_of("mocapd", {"actor1"}, 2000, false, "studio-a"),
                                daemon_of("mocapd", {"actor1"}, 1000, false, "studio-a"))
                  .has_value());
}

}  // namespace
}  // namespace mocap::server
