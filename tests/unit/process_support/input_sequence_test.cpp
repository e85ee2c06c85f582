#include "process_support/input_sequence.h"

#include <gtest/gtest.h>

namespace exo {
namespace {

TEST(InputSequence, SortsInputsAndCountsWhatIsNotStepped) {
  NodeCounters counters;
  InputSequence inputs(counters);
  EXPECT_EQ(inputs.admit(true, 0), InputVerdict::fresh);
  inputs.processed(0);
  EXPECT_EQ(inputs.admit(true, 0), InputVerdict::repeat);  // a lockstep resend
  EXPECT_EQ(inputs.admit(true, 1), InputVerdict::fresh);
  inputs.processed(1);
  EXPECT_EQ(inputs.admit(true, 4), InputVerdict::fresh);   // 2 and 3 lost
  inputs.processed(4);
  EXPECT_EQ(inputs.admit(true, 3), InputVerdict::stale);   // late: never steps back
  EXPECT_EQ(inputs.admit(false, 5), InputVerdict::rejected);
  EXPECT_EQ(inputs.admit(true, 5), InputVerdict::fresh);   // a rejected sample does not advance the seq
  EXPECT_EQ(counters.samples_processed.load(), 3u);
  EXPECT_EQ(counters.last_seq.load(), 4u);
  EXPECT_EQ(counters.lost_samples.load(), 2u);
  EXPECT_EQ(counters.stale_inputs.load(), 1u);
  EXPECT_EQ(counters.non_finite_inputs.load(), 1u);
}

TEST(InputSequence, FirstSampleMayHaveAnySeq) {
  NodeCounters counters;
  InputSequence inputs(counters);
  EXPECT_EQ(inputs.admit(true, 41), InputVerdict::fresh);  // a process started late
  EXPECT_EQ(counters.lost_samples.load(), 0u);
}

}  // namespace
}  // namespace exo
