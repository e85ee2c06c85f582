// The schedule of exo-packet-delayer (packet_schedule.h): fixed delay, order kept, seeded drops.
#include "packet_schedule.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace exo::netfault {
namespace {

constexpr std::int64_t ms = 1'000'000;

TEST(PacketSchedule, ReleasesEveryPacketTheDelayAfterItArrivedWithoutDrops) {
  PacketSchedule s({2 * ms, 0.0, 7});
  for (std::int64_t t : {0 * ms, 5 * ms, 11 * ms, 30 * ms}) {
    const PacketDecision d = s.on_packet(t);
    EXPECT_FALSE(d.drop);
    EXPECT_EQ(d.release_ns, t + 2 * ms);
  }
}

TEST(PacketSchedule, KeepsOrderAPacketNeverLeavesBeforeOneThatCameEarlier) {
  // Arrivals 0.1 ms apart with a 2 ms delay: each is released 2 ms after it came, in order; a
  // burst with equal stamps leaves at the same instant, in arrival order.
  PacketSchedule s({2 * ms, 0.0, 7});
  std::int64_t previous = -1;
  for (std::int64_t t : {0 * ms, ms / 10, ms / 10, ms / 10, 3 * ms}) {
    const PacketDecision d = s.on_packet(t);
    EXPECT_GE(d.release_ns, previous);
    EXPECT_EQ(d.release_ns, t + 2 * ms);
    previous = d.release_ns;
  }
}

TEST(PacketSchedule, DropsTheAskedFractionAndTheSameSeedDropsTheSamePackets) {
  constexpr int n = 100'000;
  PacketSchedule a({0, 0.05, 42}), b({0, 0.05, 42}), c({0, 0.05, 43});
  int dropped = 0, same_as_b = 0, same_as_c = 0;
  for (int i = 0; i < n; ++i) {
    const bool da = a.on_packet(i).drop;
    dropped += da;
    same_as_b += da == b.on_packet(i).drop;
    same_as_c += da == c.on_packet(i).drop;
  }
  const double sigma = std::sqrt(0.05 * 0.95 / n);
  EXPECT_NEAR(static_cast<double>(dropped) / n, 0.05, 5 * sigma);
  EXPECT_EQ(same_as_b, n) << "one seed, one sequence";
  EXPECT_LT(same_as_c, n) << "another seed, another sequence";
}

TEST(PacketSchedule, ProbabilitiesZeroAndOneDropNoneAndAll) {
  PacketSchedule none({ms, 0.0, 1}), all({ms, 1.0, 1});
  for (int i = 0; i < 1000; ++i) {
    EXPECT_FALSE(none.on_packet(i).drop);
    EXPECT_TRUE(all.on_packet(i).drop);
  }
}

TEST(PacketSchedule, RefusesANegativeDelayOrAProbabilityOutsideZeroToOne) {
  EXPECT_THROW(PacketSchedule({-1, 0.0, 1}), std::invalid_argument);
  EXPECT_THROW(PacketSchedule({0, 1.5, 1}), std::invalid_argument);
  EXPECT_THROW(PacketSchedule({0, -0.1, 1}), std::invalid_argument);
  EXPECT_THROW(PacketSchedule({0, std::nan(""), 1}), std::invalid_argument);
}

TEST(DelayStats, QuantilesAndMaxOfTheAchievedDelays) {
  DelayStats stats;
  EXPECT_EQ(stats.quantile(0.5), 0);
  for (std::int64_t d : {5, 1, 3, 2, 4}) stats.add(d);
  EXPECT_EQ(stats.count(), 5u);
  EXPECT_EQ(stats.quantile(0.5), 3);
  EXPECT_EQ(stats.quantile(0.0), 1);
  EXPECT_EQ(stats.quantile(1.0), 5);
  EXPECT_EQ(stats.max(), 5);
}

}  // namespace
}  // namespace exo::netfault
