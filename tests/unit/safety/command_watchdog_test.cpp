#include "safety/command_watchdog.h"

#include <gtest/gtest.h>

namespace exo {
namespace {

TEST(CommandWatchdog, CommandsOnTimeNeverTrip) {
  CommandWatchdog w(5);
  for (std::uint64_t k = 1; k < 1000; ++k) EXPECT_FALSE(w.at_tick(k, true, k - 1)) << k;
  EXPECT_EQ(w.trips(), 0u);
}

TEST(CommandWatchdog, TripsExactlyAfterTheTimeoutAndUntilANewCommand) {
  CommandWatchdog w(3);
  // Commands up to seq 9 on time (the one for 9 was due at tick 10), then nothing.
  for (std::uint64_t k = 1; k <= 10; ++k) EXPECT_FALSE(w.at_tick(k, true, k - 1));
  EXPECT_FALSE(w.at_tick(11, true, 9));  // 1 period without a new command
  EXPECT_FALSE(w.at_tick(12, true, 9));  // 2
  EXPECT_TRUE(w.at_tick(13, true, 9));   // 3 = the timeout: safe torque from here
  EXPECT_TRUE(w.engaged());
  EXPECT_TRUE(w.at_tick(14, true, 9));
  EXPECT_FALSE(w.at_tick(15, true, 14));  // a fresh command: back to it at once
  EXPECT_FALSE(w.engaged());
  EXPECT_EQ(w.trips(), 2u);
  EXPECT_EQ(w.episodes(), 1u);
}

TEST(CommandWatchdog, NoCommandEverTripsFromTheTimeout) {
  CommandWatchdog w(4);
  EXPECT_FALSE(w.at_tick(1, false, 0));
  EXPECT_FALSE(w.at_tick(3, false, 0));
  EXPECT_TRUE(w.at_tick(4, false, 0));
}

TEST(CommandWatchdog, CountsSeparateEpisodes) {
  CommandWatchdog w(1);
  EXPECT_TRUE(w.at_tick(5, true, 2));
  EXPECT_TRUE(w.at_tick(6, true, 2));
  EXPECT_FALSE(w.at_tick(7, true, 6));
  EXPECT_TRUE(w.at_tick(9, true, 6));
  EXPECT_EQ(w.trips(), 3u);
  EXPECT_EQ(w.episodes(), 2u);
}

TEST(CommandWatchdog, ZeroTimeoutDisablesIt) {
  CommandWatchdog w(0);
  EXPECT_FALSE(w.at_tick(100000, false, 0));
  EXPECT_EQ(w.trips(), 0u);
}

TEST(CommandWatchdog, SafeTorqueIsZero) { EXPECT_TRUE(CommandWatchdog::safe_torque().isZero(0.0)); }

}  // namespace
}  // namespace exo
