// The two-way clock exchange through statuses: the estimator's bound, and PeerStatuses feeding it
// from the echoes (and taking one boot id as one clock).
#include "metrics/clock_offset.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>

#include "process_support/peer_statuses.h"
#include "realtime/boot_id.h"

namespace exo {
namespace {

TEST(ClockOffsetEstimator, SymmetricDelaysGiveTheOffsetExactlyAndHalfTheRoundTripAsBound) {
  ClockOffsetEstimator e;
  // Peer 7 ms ahead; 100 µs each way; the peer holds the echo 0.4 s before its next status.
  const std::int64_t offset = 7'000'000;
  const std::int64_t t1 = 1'000'000'000;
  EXPECT_TRUE(e.add({t1, t1 + offset + 100'000, t1 + offset + 400'100'000, t1 + 400'200'000}));
  const auto o = e.estimate();
  ASSERT_TRUE(o);
  EXPECT_EQ(o->offset_ns, offset);
  EXPECT_EQ(o->uncertainty_ns, 100'000);
  EXPECT_FALSE(o->same_clock);
}

TEST(ClockOffsetEstimator, TheTrueOffsetLiesWithinTheBoundWhateverTheAsymmetry) {
  const std::int64_t offset = -3'000'000'000;  // the peer's clock 3 s behind
  for (const auto& [out_ns, back_ns] : {std::pair{10'000, 900'000}, std::pair{900'000, 10'000}, std::pair{0, 0}}) {
    ClockOffsetEstimator e;
    const std::int64_t t1 = 5'000'000'000;
    const std::int64_t t2 = t1 + offset + out_ns;
    const std::int64_t t3 = t2 + 250'000'000;
    ASSERT_TRUE(e.add({t1, t2, t3, t3 - offset + back_ns}));
    const auto o = e.estimate();
    ASSERT_TRUE(o);
    EXPECT_LE(std::abs(o->offset_ns - offset), o->uncertainty_ns) << out_ns << " " << back_ns;
    EXPECT_EQ(o->uncertainty_ns, (out_ns + back_ns + 1) / 2);
  }
}

TEST(ClockOffsetEstimator, KeepsTheTightestOfTheWindowAndRefusesWhatIsNotCausal) {
  ClockOffsetEstimator e;
  EXPECT_FALSE(e.estimate());
  EXPECT_FALSE(e.add({0, 1, 2, 3}));                  // unset stamp
  EXPECT_FALSE(e.add({100, 200, 150, 400}));          // the peer answered before it received
  EXPECT_FALSE(e.add({1000, 1500, 1600, 1050}));      // round trip below zero
  std::int64_t t = 1'000'000;
  const auto exchange = [&](std::int64_t round_trip_ns) {
    t += 1'000'000'000;
    return ClockExchange{t, t + round_trip_ns / 2, t + round_trip_ns / 2 + 1000, t + round_trip_ns + 1000};
  };
  EXPECT_TRUE(e.add(exchange(800'000)));
  EXPECT_TRUE(e.add(exchange(60'000)));  // the tightest
  EXPECT_TRUE(e.add(exchange(500'000)));
  const ClockExchange again = exchange(500'000);
  EXPECT_TRUE(e.add(again));
  EXPECT_FALSE(e.add(again));  // the same echo once more: not a new exchange
  EXPECT_EQ(e.estimate()->uncertainty_ns, 30'000);
  EXPECT_EQ(e.estimate()->exchanges, 4u);
  for (std::size_t i = 0; i < ClockOffsetEstimator::window; ++i) e.add(exchange(400'000));
  EXPECT_EQ(e.estimate()->uncertainty_ns, 200'000);  // the tight one left the window
}

exo_msgs::ProcessStatus named(const char* name, std::uint8_t boot) {
  exo_msgs::ProcessStatus s;
  std::array<char, 32> raw{};
  std::strncpy(raw.data(), name, 31);
  s.process_name(raw);
  std::array<std::uint8_t, 16> id{};
  id[0] = boot;
  s.boot_id(id);
  return s;
}

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

TEST(PeerStatusesClock, AnEchoOfThisProcesssStatusGivesThePeersOffsetWithinItsBound) {
  PeerStatuses peers;
  peers.identify_as("monitor", {9});
  exo_msgs::ProcessStatus plant = named("plant", 1);
  EXPECT_FALSE(peers.clock_offset("plant"));  // never heard
  peers.update(plant);
  EXPECT_FALSE(peers.clock_offset("plant"));  // heard, but nothing echoed yet
  // The plant's clock 5 s ahead. The monitor's status (t1, 2 ms ago) reached the plant 100 µs
  // later (t2, plant clock); the plant's status echoing it is written now (t3) and arrives in
  // update() (t4): both one-way delays are ≥ 0, so the true 5 s must lie within the bound.
  const std::int64_t ahead = 5'000'000'000;
  const std::int64_t t1 = monotonic_ns() - 2'000'000;
  exo_msgs::StatusEcho echo;
  echo.peer_timestamp_ns(t1);
  echo.received_ns(t1 + ahead + 100'000);
  plant.echoes()[3] = echo;  // the monitor's slot
  plant.timestamp_ns(monotonic_ns() + ahead);
  peers.update(plant);
  const auto o = peers.clock_offset("plant");
  ASSERT_TRUE(o);
  EXPECT_FALSE(o->same_clock);
  EXPECT_LE(std::abs(o->offset_ns - ahead), o->uncertainty_ns);
  EXPECT_LT(o->uncertainty_ns, 100'000'000);  // the test's own stalls aside, about 1 ms
  // What the monitor's own next status echoes: the plant's status and when it came.
  const auto echoes = peers.echoes();
  EXPECT_EQ(echoes[0].peer_timestamp_ns(), plant.timestamp_ns());
  EXPECT_GT(echoes[0].received_ns(), t1);
  EXPECT_EQ(echoes[1].peer_timestamp_ns(), 0);  // no observer heard
}

TEST(PeerStatusesClock, TheSameBootIdIsOneClockExactly) {
  PeerStatuses peers;
  peers.identify_as("monitor", {1});
  peers.update(named("observer", 1));
  const auto o = peers.clock_offset("observer");
  ASSERT_TRUE(o);
  EXPECT_TRUE(o->same_clock);
  EXPECT_EQ(o->offset_ns, 0);
  EXPECT_EQ(o->uncertainty_ns, 0);
  // An unreadable own boot id (all zero) matches nobody's.
  PeerStatuses unknown;
  unknown.identify_as("monitor", {});
  unknown.update(named("observer", 0));
  EXPECT_FALSE(unknown.clock_offset("observer"));
}

TEST(BootId, ParsesTheKernelsUuidAndRefusesAnythingElse) {
  const rt::BootId id = rt::parse_boot_id("0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0\n");
  EXPECT_EQ(id[0], 0x0f);
  EXPECT_EQ(id[15], 0xf0);
  EXPECT_EQ(rt::parse_boot_id("0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1"), rt::BootId{});  // short
  EXPECT_EQ(rt::parse_boot_id("0f1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0ff"), rt::BootId{});  // long
  EXPECT_EQ(rt::parse_boot_id("0g1e2d3c-4b5a-6978-8796-a5b4c3d2e1f0"), rt::BootId{});  // not hex
  EXPECT_NE(rt::boot_id(), rt::BootId{});  // this host's, from /proc
}

}  // namespace
}  // namespace exo
