#include "realtime/stop_signal.h"

#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>

#include <chrono>
#include <thread>

namespace exo::rt {
namespace {

class StopSignal : public ::testing::Test {
 protected:
  void SetUp() override {
    install_stop_signal_handlers();
    clear_stop_request();
  }
  void TearDown() override { clear_stop_request(); }
};

TEST_F(StopSignal, RaiseSigintSetsTheStopFlag) {
  ASSERT_FALSE(stop_requested());
  ASSERT_EQ(raise(SIGINT), 0);  // handled: the test process survives
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal_number(), SIGINT);
}

TEST_F(StopSignal, SigtermMakesTheEventFdReadable) {
  ASSERT_GE(stop_event_fd(), 0);
  ASSERT_EQ(raise(SIGTERM), 0);
  pollfd waiter{stop_event_fd(), POLLIN, 0};
  EXPECT_EQ(poll(&waiter, 1, 0), 1);
  EXPECT_EQ(stop_signal_number(), SIGTERM);
}

TEST_F(StopSignal, WaitForStopWakesWhenAnotherThreadRequestsIt) {
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    request_stop();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(wait_for_stop(std::chrono::seconds(10)));
  stopper.join();
  // Woken by the eventfd, not by the 10 s timeout (2 s leaves room for a loaded machine).
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST_F(StopSignal, WaitForStopTimesOutWithoutARequest) {
  EXPECT_FALSE(wait_for_stop(std::chrono::milliseconds(30)));
}

}  // namespace
}  // namespace exo::rt
