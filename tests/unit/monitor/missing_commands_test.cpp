// MissingCommands: each sample without a command gets the reason the next command's masks give
// (where the chain plant -> observer -> controller -> plant broke), or stays undetermined.
#include "missing_commands.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace exo {
namespace {

exo_msgs::SampleLog without_command(std::uint64_t seq) {
  exo_msgs::SampleLog r;
  r.truth().seq(seq);
  r.command_received(false);
  return r;
}

/// The record of `seq` with its command, whose masks (bit i: seq − 1 − i) say what each process
/// saw and sent.
exo_msgs::SampleLog with_command(std::uint64_t seq, std::uint64_t controller_sent, std::uint64_t controller_saw,
                                 std::uint64_t observer_sent, std::uint64_t observer_saw) {
  exo_msgs::SampleLog r;
  r.truth().seq(seq);
  r.command_received(true);
  r.command().seq(seq);
  r.command().outputs_published_mask(controller_sent);
  r.command().inputs_seen_mask(controller_saw);
  r.command().estimate().outputs_published_mask(observer_sent);
  r.command().estimate().inputs_seen_mask(observer_saw);
  return r;
}

using R = MissingCommandReason;

TEST(MissingCommands, EachSampleGetsWhereItsChainBroke) {
  MissingCommands m;
  m.record(with_command(9, ~0ULL, ~0ULL, ~0ULL, ~0ULL));
  for (std::uint64_t k = 10; k < 15; ++k) m.record(without_command(k));
  // Command 15: bit i is 14 − i. 14 sent by the controller; 13 seen by it, not sent; 12 sent by
  // the observer, not seen by the controller; 11 seen by the observer only; 10 never seen.
  m.record(with_command(15, /*controller_sent=*/0b00001 | 0b100000, /*controller_saw=*/0b00011 | 0b100000,
                        /*observer_sent=*/0b00111 | 0b100000, /*observer_saw=*/0b01111 | 0b100000));
  m.finish();
  EXPECT_EQ(m.count(R::command_not_taken), 1u);
  EXPECT_EQ(m.count(R::estimate_not_answered), 1u);
  EXPECT_EQ(m.count(R::estimate_not_received), 1u);
  EXPECT_EQ(m.count(R::measurement_not_answered), 1u);
  EXPECT_EQ(m.count(R::measurement_not_received), 1u);
  EXPECT_EQ(m.count(R::undetermined), 0u);
  const std::vector<MissingCommandRun>& runs = m.runs();
  ASSERT_EQ(runs.size(), 5u);  // one seq each, oldest first
  EXPECT_EQ(runs[0].first_seq, 10u);
  EXPECT_EQ(runs[0].reason, R::measurement_not_received);
  EXPECT_EQ(runs[4].first_seq, 14u);
  EXPECT_EQ(runs[4].reason, R::command_not_taken);
}

TEST(MissingCommands, ConsecutiveSamplesOfOneReasonAreOneRun) {
  MissingCommands m;
  for (std::uint64_t k = 0; k < 4; ++k) m.record(without_command(k));
  m.record(with_command(4, 0b1111, 0b1111, 0b1111, 0b1111));  // 0..3 all sent by the controller
  m.finish();
  ASSERT_EQ(m.runs().size(), 1u);
  EXPECT_EQ(m.runs()[0].first_seq, 0u);
  EXPECT_EQ(m.runs()[0].last_seq, 3u);
  EXPECT_EQ(m.runs()[0].reason, R::command_not_taken);
  EXPECT_EQ(m.count(R::command_not_taken), 4u);
}

TEST(MissingCommands, BeyondTheMasksReachOrWithoutALaterCommandItIsUndetermined) {
  MissingCommands m;
  // A stopped controller: 100 samples without a command, then one command whose masks reach
  // back 64 samples (all sent by the controller); then 3 more without any command, to the end.
  for (std::uint64_t k = 0; k < 100; ++k) m.record(without_command(k));
  m.record(with_command(100, ~0ULL, ~0ULL, ~0ULL, ~0ULL));
  for (std::uint64_t k = 101; k < 104; ++k) m.record(without_command(k));
  m.finish();
  EXPECT_EQ(m.count(R::undetermined), 36u + 3u);  // 0..35 out of reach, 101..103 never followed
  EXPECT_EQ(m.count(R::command_not_taken), 64u);       // 36..99
  ASSERT_EQ(m.runs().size(), 3u);
  EXPECT_EQ(m.runs()[0].last_seq, 35u);
  EXPECT_EQ(m.runs()[1].first_seq, 36u);
  EXPECT_EQ(m.runs()[2].first_seq, 101u);
  EXPECT_EQ(m.runs()[2].reason, R::undetermined);
}

}  // namespace
}  // namespace exo

namespace exo {
namespace {

TEST(MissingCommands, RunsPastTheListAreCountedNotListed) {
  MissingCommands m;
  // Every other sample without a command: one run each.
  const std::uint64_t runs = MissingCommands::max_runs + 5;
  for (std::uint64_t k = 0; k < 2 * runs; k += 2) {
    m.record(without_command(k));
    m.record(with_command(k + 1, ~0ULL, ~0ULL, ~0ULL, ~0ULL));
  }
  m.finish();
  EXPECT_EQ(m.runs().size(), MissingCommands::max_runs);
  EXPECT_EQ(m.runs_not_listed(), 5u);
  EXPECT_EQ(m.count(MissingCommandReason::command_not_taken), runs);
}

TEST(MissingCommands, SixtyFourWaitingAndOneMoreFitWithoutLoss) {
  MissingCommands m;
  m.record(with_command(0, 0, 0, 0, 0));
  for (std::uint64_t k = 1; k <= 65; ++k) m.record(without_command(k));
  m.record(with_command(66, ~0ULL, ~0ULL, ~0ULL, ~0ULL));  // reaches 2..65; 1 is out of reach
  m.finish();
  EXPECT_EQ(m.count(MissingCommandReason::undetermined), 1u);
  EXPECT_EQ(m.count(MissingCommandReason::command_not_taken), 64u);
}

}  // namespace
}  // namespace exo
