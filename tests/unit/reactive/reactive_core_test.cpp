// ReactiveCore with the observer's and the controller's steppers over the in-memory transport:
// what it does with fresh, repeated, stale and non-finite inputs, and with refused writes.
#include "process_support/reactive_core.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "controller_core.h"
#include "observer_core.h"
#include "process_support/in_memory_transport.h"
#include "reactive_fixtures.h"

namespace exo {
namespace {

using testing::fake_now_ns;
using testing::measurement_of;
using testing::measurements;
using testing::shipped;

class ObserverCoreTest : public ::testing::Test {
 protected:
  Scenario scenario = shipped("ekf");
  std::vector<exo_msgs::JointMeasurement> y = measurements(scenario, 8);
  NodeCounters counters;
  InMemoryOutbox<exo_msgs::StateEstimate> outbox;
  ObserverCore core{ObserverStepper(scenario), outbox, counters, &fake_now_ns};
};

TEST_F(ObserverCoreTest, AnswersEveryFreshMeasurementOnceWithItsSeqAndStamps) {
  for (std::uint64_t k = 0; k < 4; ++k) {
    EXPECT_EQ(core.on_input(y[k], 100 + static_cast<std::int64_t>(k)), ReactiveStatus::fresh);
  }
  ASSERT_EQ(outbox.written.size(), 4u);
  for (std::uint64_t k = 0; k < 4; ++k) {
    EXPECT_EQ(outbox.written[k].seq(), k);
    EXPECT_EQ(outbox.written[k].observer_receive_ns(), 100 + static_cast<std::int64_t>(k));
    EXPECT_GT(outbox.written[k].observer_publish_ns(), 0);
  }
  EXPECT_EQ(counters.samples_processed.load(), 4u);
  EXPECT_EQ(counters.last_seq.load(), 3u);
  EXPECT_EQ(counters.lost_samples.load() + counters.stale_inputs.load() + counters.non_finite_inputs.load() +
                counters.failed_writes.load(),
            0u);
}

TEST_F(ObserverCoreTest, ResendIsAnsweredFromTheCacheWithoutStepping) {
  NodeCounters reference_counters;
  InMemoryOutbox<exo_msgs::StateEstimate> reference_outbox;
  ObserverCore reference{ObserverStepper(scenario), reference_outbox, reference_counters, &fake_now_ns};

  core.on_input(y[0], 1);
  core.on_input(y[1], 2);
  EXPECT_EQ(core.on_input(y[1], 3), ReactiveStatus::repeat);  // the plant resent y_1 (lockstep)
  EXPECT_EQ(core.on_input(y[1], 4), ReactiveStatus::repeat);
  core.on_input(y[2], 5);
  for (std::size_t k = 0; k < 3; ++k) reference.on_input(y[k], 1);

  ASSERT_EQ(outbox.written.size(), 5u);
  EXPECT_TRUE(outbox.written[2] == outbox.written[1]);  // the cached answer, its stamps included
  EXPECT_TRUE(outbox.written[3] == outbox.written[1]);
  EXPECT_EQ(counters.samples_processed.load(), 3u);
  // The observer did not step on the resends: its estimate for y_2 is the one without them.
  EXPECT_EQ(outbox.written[4].x_hat(), reference_outbox.written[2].x_hat());
  EXPECT_EQ(outbox.written[4].secondary_x_hat(), reference_outbox.written[2].secondary_x_hat());
  EXPECT_EQ(outbox.written[4].d_hat(), reference_outbox.written[2].d_hat());
}

TEST_F(ObserverCoreTest, StaleMeasurementIsDroppedAndCounted) {
  for (std::size_t k = 0; k < 3; ++k) core.on_input(y[k], 1);
  EXPECT_EQ(core.on_input(y[1], 2), ReactiveStatus::stale);
  EXPECT_EQ(core.on_input(y[0], 2), ReactiveStatus::stale);
  EXPECT_EQ(outbox.written.size(), 3u);
  EXPECT_EQ(counters.stale_inputs.load(), 2u);
  EXPECT_EQ(counters.samples_processed.load(), 3u);
  EXPECT_EQ(counters.last_seq.load(), 2u);
}

TEST_F(ObserverCoreTest, NonFiniteMeasurementIsRejectedAndLeavesTheStateAlone) {
  NodeCounters reference_counters;
  InMemoryOutbox<exo_msgs::StateEstimate> reference_outbox;
  ObserverCore reference{ObserverStepper(scenario), reference_outbox, reference_counters, &fake_now_ns};

  core.on_input(y[0], 1);
  exo_msgs::JointMeasurement bad = y[1];
  bad.angles_rad()[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(core.on_input(bad, 2), ReactiveStatus::rejected);
  bad = y[1];
  bad.applied_torque_Nm()[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(core.on_input(bad, 2), ReactiveStatus::rejected);
  EXPECT_EQ(core.on_input(y[1], 3), ReactiveStatus::fresh);  // the good copy still counts as new
  reference.on_input(y[0], 1);
  reference.on_input(y[1], 1);

  EXPECT_EQ(counters.non_finite_inputs.load(), 2u);
  ASSERT_EQ(outbox.written.size(), 2u);
  EXPECT_EQ(outbox.written[1].x_hat(), reference_outbox.written[1].x_hat());
  EXPECT_EQ(outbox.written[1].secondary_x_hat(), reference_outbox.written[1].secondary_x_hat());
}

TEST_F(ObserverCoreTest, SkippedSeqsAreCountedLost) {
  core.on_input(y[0], 1);
  core.on_input(y[1], 1);
  EXPECT_EQ(core.on_input(y[5], 1), ReactiveStatus::fresh);
  EXPECT_EQ(core.on_input(y[7], 1), ReactiveStatus::fresh);
  EXPECT_EQ(counters.lost_samples.load(), 4u);  // 2, 3, 4 and 6
  EXPECT_EQ(counters.samples_processed.load(), 4u);
  EXPECT_EQ(outbox.written.back().seq(), 7u);
}

TEST_F(ObserverCoreTest, EveryOutputSaysWhichEarlierSeqsCameAndWhichWereAnswered) {
  // y_0, y_1 answered; y_2 never comes; y_3 answered; y_4 comes but its answer is refused;
  // y_5 answered; then y_2 arrives late (seen, stale: not answered); y_6 answered.
  core.on_input(y[0], 1);
  core.on_input(y[1], 1);
  core.on_input(y[3], 1);
  outbox.refuse = true;
  core.on_input(y[4], 1);
  outbox.refuse = false;
  core.on_input(y[5], 1);
  EXPECT_EQ(core.on_input(y[2], 1), ReactiveStatus::stale);
  core.on_input(y[6], 1);
  ASSERT_EQ(outbox.written.size(), 5u);  // 0, 1, 3, 5, 6
  const auto& first = outbox.written[0];
  EXPECT_EQ(first.inputs_seen_mask(), 0u);  // nothing before seq 0
  EXPECT_EQ(first.outputs_published_mask(), 0u);
  // Bit i is seq − 1 − i. For y_5: 4, 3, 1, 0 seen (bits 0, 1, 3, 4); 3, 1, 0 answered (bits 1, 3, 4).
  const auto& fifth = outbox.written[3];
  ASSERT_EQ(fifth.seq(), 5u);
  EXPECT_EQ(fifth.inputs_seen_mask(), 0b11011u);
  EXPECT_EQ(fifth.outputs_published_mask(), 0b11010u);
  // For y_6: 5, 4, 3, 2 (late), 1, 0 seen; 5, 3, 1, 0 answered.
  const auto& sixth = outbox.written[4];
  ASSERT_EQ(sixth.seq(), 6u);
  EXPECT_EQ(sixth.inputs_seen_mask(), 0b111111u);
  EXPECT_EQ(sixth.outputs_published_mask(), 0b110101u);
}

TEST_F(ObserverCoreTest, RefusedWritesAreCountedAndTheCacheStillAnswersTheResend) {
  outbox.refuse = true;
  EXPECT_EQ(core.on_input(y[0], 1), ReactiveStatus::fresh);  // stepped on, answer refused
  EXPECT_EQ(core.on_input(y[0], 2), ReactiveStatus::repeat);  // its resend: refused again
  EXPECT_EQ(counters.failed_writes.load(), 2u);
  EXPECT_EQ(outbox.refused, 2u);
  outbox.refuse = false;
  EXPECT_EQ(core.on_input(y[0], 3), ReactiveStatus::repeat);  // the transport is back: the cached answer
  ASSERT_EQ(outbox.written.size(), 1u);
  EXPECT_EQ(outbox.written[0].seq(), 0u);
  EXPECT_EQ(outbox.written[0].observer_receive_ns(), 1);
  EXPECT_EQ(counters.failed_writes.load(), 2u);
  EXPECT_EQ(counters.samples_processed.load(), 1u);
}

class ControllerCoreTest : public ::testing::Test {
 protected:
  Scenario scenario = shipped("nominal");
  NodeCounters counters;
  InMemoryOutbox<exo_msgs::TorqueCommand> outbox;
  ControllerCore core{ControllerStepper(scenario), outbox, counters, &fake_now_ns};

  /// The estimates an observer sends for the first n samples of the run.
  std::vector<exo_msgs::StateEstimate> estimates(std::size_t n) {
    NodeCounters observer_counters;
    InMemoryOutbox<exo_msgs::StateEstimate> observer_outbox;
    ObserverCore observer{ObserverStepper(scenario), observer_outbox, observer_counters, &fake_now_ns};
    for (const auto& m : measurements(scenario, n)) observer.on_input(m, 1);
    return observer_outbox.written;
  }
};

TEST_F(ControllerCoreTest, AnswersFreshEstimatesResendsFromTheCacheAndDropsTheRest) {
  const auto e = estimates(4);
  EXPECT_EQ(core.on_input(e[0], 10), ReactiveStatus::fresh);
  EXPECT_EQ(core.on_input(e[2], 11), ReactiveStatus::fresh);   // e_1 lost
  EXPECT_EQ(core.on_input(e[2], 12), ReactiveStatus::repeat);  // a resend
  EXPECT_EQ(core.on_input(e[1], 13), ReactiveStatus::stale);
  exo_msgs::StateEstimate bad = e[3];
  bad.d_hat()[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(core.on_input(bad, 14), ReactiveStatus::rejected);

  ASSERT_EQ(outbox.written.size(), 3u);
  EXPECT_EQ(outbox.written[0].seq(), 0u);
  EXPECT_EQ(outbox.written[1].seq(), 2u);
  EXPECT_EQ(outbox.written[1].controller_receive_ns(), 11);
  EXPECT_TRUE(outbox.written[2] == outbox.written[1]);
  EXPECT_EQ(counters.samples_processed.load(), 2u);
  EXPECT_EQ(counters.lost_samples.load(), 1u);
  EXPECT_EQ(counters.stale_inputs.load(), 1u);
  EXPECT_EQ(counters.non_finite_inputs.load(), 1u);
  EXPECT_EQ(counters.failed_writes.load(), 0u);
}

TEST_F(ControllerCoreTest, RefusedWritesAreCounted) {
  const auto e = estimates(2);
  outbox.refuse = true;
  core.on_input(e[0], 1);
  core.on_input(e[1], 1);
  EXPECT_EQ(counters.failed_writes.load(), 2u);
  EXPECT_EQ(counters.samples_processed.load(), 2u);
  EXPECT_TRUE(outbox.written.empty());
}

}  // namespace
}  // namespace exo
