// PeerReconnect and the dead-on-this-host rule (process_support/peer_reconnect.h): a dead local
// peer ends at once, any other lost peer is waited for, comes back or times out; on a fake clock.
#include "process_support/peer_reconnect.h"

#include <cstdint>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace exo {
namespace {

constexpr std::int64_t ms = 1'000'000;
constexpr std::int64_t s = 1000 * ms;

/// A participant's GUID as Fast DDS 2.9 makes it: vendor 01.0f, host id, pid (low 16 bits, LE).
SampleSource guid(std::uint16_t host_id, std::int64_t pid, std::uint8_t entity = 3) {
  SampleSource g;
  g.writer_guid = {0x01, 0x0f, static_cast<std::uint8_t>(host_id >> 8), static_cast<std::uint8_t>(host_id & 0xff),
                   static_cast<std::uint8_t>(pid & 0xff), static_cast<std::uint8_t>((pid >> 8) & 0xff), 0, 0,
                   1, 0, 0, 0, 0, 0, 1, entity};
  return g;
}

bool no_process(std::int64_t) noexcept { return false; }
bool every_process(std::int64_t) noexcept { return true; }

TEST(DeadOnThisHost, OnlyAPeerOfThisHostWhosePidIsGone) {
  const SampleSource own = guid(0x1234, 100, 0xc2);
  EXPECT_TRUE(dead_on_this_host(guid(0x1234, 4242), own, 4242, no_process));
  EXPECT_FALSE(dead_on_this_host(guid(0x1234, 4242), own, 4242, every_process)) << "a live pid: wait for it";
  EXPECT_FALSE(dead_on_this_host(guid(0x5678, 4242), own, 4242, no_process)) << "another host: wait for it";
  EXPECT_FALSE(dead_on_this_host(guid(0x1234, 4242), own, 4243, no_process)) << "a pid that is not the GUID's";
  EXPECT_FALSE(dead_on_this_host(guid(0x1234, 4242), own, 0, no_process)) << "no pid known";
  EXPECT_FALSE(dead_on_this_host(SampleSource{}, own, 4242, no_process)) << "an unknown GUID";
  // The prefix keeps the pid's low 16 bits only.
  EXPECT_TRUE(pid_matches_guid(guid(1, 0x12345), 0x12345));
  EXPECT_TRUE(pid_matches_guid(guid(1, 0x12345), 0x2345));
}

TEST(ProcessExists, ThisProcessExistsAndAReapedChildDoesNot) {
  EXPECT_TRUE(process_exists(getpid()));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_FALSE(process_exists(child));
  EXPECT_FALSE(process_exists(0));
  EXPECT_FALSE(process_exists(-1));
}

TEST(PeerReconnect, ADeadLocalPeerEndsAtOnceWithoutWaiting) {
  PeerReconnect r(60 * s);
  EXPECT_EQ(r.update(false, true, false, 0, 1 * s), ReconnectEvent::none);
  EXPECT_EQ(r.update(true, false, true, 2 * s, 5 * s), ReconnectEvent::dead);
  EXPECT_TRUE(r.ended());
  EXPECT_EQ(r.waited_ns(6 * s), 0);
  EXPECT_EQ(r.update(false, true, false, 0, 7 * s), ReconnectEvent::none) << "over is over";
}

TEST(PeerReconnect, ALostPeerIsWaitedForAndItsOutageMeasuredWhenItIsBack) {
  PeerReconnect r(60 * s);
  // Gone at 10 s (its last status), the silence rule holds at 13 s: lost, waiting.
  EXPECT_EQ(r.update(true, false, false, 10 * s, 13 * s), ReconnectEvent::lost);
  EXPECT_TRUE(r.waiting());
  for (std::int64_t t = 13 * s + 20 * ms; t < 40 * s; t += 20 * ms) {
    ASSERT_EQ(r.update(true, false, false, 10 * s, t), ReconnectEvent::none) << t;
  }
  EXPECT_EQ(r.waited_ns(40 * s), 27 * s);
  // Matched again, statuses fresh: back, 31.5 s after it went away.
  EXPECT_EQ(r.update(false, true, false, 41500 * ms, 41500 * ms), ReconnectEvent::back);
  EXPECT_FALSE(r.waiting());
  EXPECT_FALSE(r.ended());
  EXPECT_EQ(r.outage_ns(), 31500 * ms);
  EXPECT_EQ(r.reconnections(), 1u);
  // A second outage is a new wait with its own timeout.
  EXPECT_EQ(r.update(true, false, false, 50 * s, 53 * s), ReconnectEvent::lost);
  EXPECT_EQ(r.update(true, false, false, 50 * s, 53 * s + 60 * s - 1), ReconnectEvent::none);
  EXPECT_EQ(r.update(true, false, false, 50 * s, 53 * s + 60 * s), ReconnectEvent::timed_out);
  EXPECT_EQ(r.waited_ns(200 * s), 60 * s);
}

TEST(PeerReconnect, NotBackUntilPresentEvenIfTheRuleNoLongerHolds) {
  // The writer matched again but no fresh status yet: the rule no longer holds, still not present.
  PeerReconnect r(60 * s);
  EXPECT_EQ(r.update(true, false, false, 0, 3 * s), ReconnectEvent::lost);
  EXPECT_EQ(r.update(false, false, false, 0, 4 * s), ReconnectEvent::none);
  EXPECT_TRUE(r.waiting());
  EXPECT_EQ(r.update(false, true, false, 0, 5 * s), ReconnectEvent::back);
}

TEST(PeerReconnect, APeerThatDiesWhileWaitedForEndsAtOnce) {
  PeerReconnect r(60 * s);
  EXPECT_EQ(r.update(true, false, false, 0, 3 * s), ReconnectEvent::lost);
  EXPECT_EQ(r.update(true, false, true, 0, 8 * s), ReconnectEvent::dead);
  EXPECT_EQ(r.waited_ns(9 * s), 5 * s);
}

TEST(PeerReconnect, ATimeoutOfZeroEndsAtTheLossAsWithoutReconnection) {
  PeerReconnect r(0);
  EXPECT_EQ(r.update(true, false, false, 0, 3 * s), ReconnectEvent::timed_out);
  EXPECT_EQ(r.waited_ns(4 * s), 0);
}

}  // namespace
}  // namespace exo
