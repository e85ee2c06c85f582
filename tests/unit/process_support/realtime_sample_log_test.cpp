#include "process_support/realtime_sample_log.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace exo {
namespace {

exo_msgs::TorqueCommand command(std::uint64_t seq) {
  exo_msgs::TorqueCommand c;
  c.seq(seq);
  c.torque_Nm({static_cast<double>(seq), 0.0});
  return c;
}

/// A plant's tick loop in miniature: y_k written at 1000·k ns; each test attaches the commands.
struct PlantTicks {
  RealtimeSampleLog log;
  std::vector<std::uint64_t> logged;
  std::vector<bool> answered;

  explicit PlantTicks(std::uint64_t grace) : log(grace) {}
  void publish(std::uint64_t k) {
    exo_msgs::SampleLog& r = log.at(k);
    exo_msgs::PlantTruth t;
    t.seq(k);
    r.truth(t);
    r.plant_publish_ns(static_cast<std::int64_t>(1000 * k));
    r.command_received(false);
    r.command_on_time(false);
  }
  void release(std::uint64_t tick, std::uint64_t judged_end) {
    while (const exo_msgs::SampleLog* r = log.next_complete(tick, judged_end)) {
      logged.push_back(r->truth().seq());
      answered.push_back(r->command_received());
    }
  }
};

TEST(RealtimeSampleLog, AnsweredSamplesAreLoggedInOrderOnceJudged) {
  PlantTicks run(5);
  run.publish(0);
  EXPECT_EQ(run.log.attach(command(0), 400, 1), 400);  // round trip: 400 ns after y_0
  run.release(0, 0);                                   // not judged yet: nothing
  EXPECT_TRUE(run.logged.empty());
  run.log.judge(0, true, 0, 0);
  run.release(1, 1);
  ASSERT_EQ(run.logged, (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(run.log.done(), 1u);
}

TEST(RealtimeSampleLog, ALateCommandStillCompletesItsSampleWithinTheGrace) {
  PlantTicks run(5);
  for (std::uint64_t k = 0; k < 3; ++k) run.publish(k);
  run.log.judge(0, false, 1, 0);  // missed its deadline
  run.release(1, 1);
  EXPECT_TRUE(run.logged.empty());  // waits: it may still come
  EXPECT_EQ(run.log.attach(command(0), 2500, 3), 2500);
  run.release(3, 1);
  ASSERT_EQ(run.logged, (std::vector<std::uint64_t>{0}));
  EXPECT_TRUE(run.answered[0]);
  EXPECT_EQ(run.log.never_received(), 0u);
}

TEST(RealtimeSampleLog, AnOvertakenSampleIsLoggedWithoutItsCommandAtOnce) {
  PlantTicks run(5);
  for (std::uint64_t k = 0; k < 3; ++k) run.publish(k);
  run.log.judge(0, false, 1, 0);
  run.log.judge(1, true, 1, 0);
  (void)run.log.attach(command(1), 1300, 3);  // 1 came, 0 never will (older ones are dropped)
  run.release(2, 2);
  ASSERT_EQ(run.logged, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_FALSE(run.answered[0]);
  EXPECT_TRUE(run.answered[1]);
  EXPECT_EQ(run.log.never_received(), 1u);
  EXPECT_EQ(run.log.attach(command(0), 1400, 3), -1);  // too late now: counted, not attached
  EXPECT_EQ(run.log.late(), 1u);
}

TEST(RealtimeSampleLog, GivesUpAfterTheGrace) {
  PlantTicks run(3);
  for (std::uint64_t k = 0; k < 5; ++k) run.publish(k);
  run.log.judge(0, false, 1, 0);
  run.release(2, 1);  // 2 ticks: still waiting
  EXPECT_TRUE(run.logged.empty());
  run.release(3, 1);  // 3 = the grace
  ASSERT_EQ(run.logged, (std::vector<std::uint64_t>{0}));
  EXPECT_FALSE(run.answered[0]);
}

TEST(RealtimeSampleLog, AfterAStopLogsTheAnsweredPrefixAndJudgesTheLastByItsArrival) {
  PlantTicks run(5);
  for (std::uint64_t k = 0; k < 4; ++k) run.publish(k);
  run.log.judge(0, true, 0, 0);
  run.log.judge(1, true, 0, 0);
  run.log.judge(2, true, 0, 0);
  (void)run.log.attach(command(0), 100, 4);
  (void)run.log.attach(command(1), 1100, 4);
  (void)run.log.attach(command(3), 3100, 4);  // 2 never came: the prefix ends at 1
  std::vector<std::uint64_t> flushed;
  while (const auto* r = run.log.next_answered(4, 4000)) flushed.push_back(r->truth().seq());
  EXPECT_EQ(flushed, (std::vector<std::uint64_t>{0, 1}));

  PlantTicks last(5);
  last.publish(0);
  (void)last.log.attach(command(0), 900, 1);
  const auto* r = last.log.next_answered(1, 1000);  // tick 1 was due at 1000 ns: on time
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->command_on_time());
}

TEST(RealtimeSampleLog, JudgementCarriesTheCounts) {
  PlantTicks run(5);
  run.publish(0);
  run.log.judge(0, false, 7, 3);
  EXPECT_FALSE(run.log.at(0).command_on_time());
  EXPECT_EQ(run.log.at(0).deadline_misses(), 7u);
  EXPECT_EQ(run.log.at(0).watchdog_trips(), 3u);
}

TEST(RealtimeSampleLog, RejectsAGraceItCannotHold) {
  EXPECT_THROW(RealtimeSampleLog(0), std::invalid_argument);
  EXPECT_THROW(RealtimeSampleLog(RealtimeSampleLog::max_grace_ticks + 1), std::invalid_argument);
}

}  // namespace
}  // namespace exo
