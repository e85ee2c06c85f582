#include "realtime/realtime_options.h"

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <sstream>
#include <thread>
#include <stdexcept>

namespace exo::rt {
namespace {

TEST(RealtimeOptions, NothingRequestedChangesNothingAndWarnsNothing) {
  std::ostringstream log;
  const RealtimeReport report = apply_realtime_options({}, log);
  EXPECT_EQ(report.fifo_priority, 0);
  EXPECT_TRUE(report.cpu_affinity.empty());
  EXPECT_FALSE(report.memory_locked);
  EXPECT_FALSE(report.cpu_dma_latency_zero);
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_TRUE(log.str().empty());
}

TEST(RealtimeOptions, RejectsAnOutOfRangePriorityNamingIt) {
  std::ostringstream log;
  try {
    RealtimeOptions options;
    options.fifo_priority = 100;
    (void)apply_realtime_options(options, log);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string{error.what()}.find("fifo_priority"), std::string::npos);
  }
}

TEST(RealtimeOptions, FallsBackWithAWarningWhenTheCpuDoesNotExist) {
  std::ostringstream log;
  // CPU 1000 is valid for a cpu_set_t but not present on any machine this runs on.
  RealtimeOptions options;
  options.cpu_affinity = {1000};
  const RealtimeReport report = apply_realtime_options(options, log);
  EXPECT_TRUE(report.cpu_affinity.empty());
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(log.str().find("realtime: warning: CPU affinity refused"), std::string::npos);
}

TEST(RealtimeOptions, ParsesCpuListsWithRanges) {
  EXPECT_EQ(parse_cpu_list("0"), (std::vector<int>{0}));
  EXPECT_EQ(parse_cpu_list("3,0-1,1"), (std::vector<int>{0, 1, 3}));
  EXPECT_TRUE(parse_cpu_list("").empty());
  EXPECT_THROW((void)parse_cpu_list("0,"), std::invalid_argument);
  EXPECT_THROW((void)parse_cpu_list("2-1"), std::invalid_argument);
  EXPECT_THROW((void)parse_cpu_list("a"), std::invalid_argument);
}

TEST(RealtimeOptions, DescribesWhatWasInEffect) {
  RealtimeReport report;
  report.fifo_priority = 80;
  report.cpu_affinity = {0};
  report.memory_locked = true;
  EXPECT_EQ(describe(report), "fifo=80 cpus=0 mlock=on dma_latency=default");
}

// A helper thread of a real-time process pinned to CPU 0: normal scheduling, and on the CPUs the
// process was allowed before it pinned itself (never wider), minus CPU 0.
TEST(RealtimeOptions, BackgroundThreadLeavesTheControlCpu) {
  cpu_set_t inherited;
  ASSERT_EQ(sched_getaffinity(0, sizeof inherited, &inherited), 0);
  std::ostringstream log;
  RealtimeOptions pin;
  pin.cpu_affinity = {0};
  const RealtimeReport report = apply_realtime_options(pin, log);
  int policy = -1;
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  bool ok = false;
  std::thread helper([&] {
    ok = make_current_thread_background({0});
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy, &param);
    pthread_getaffinity_np(pthread_self(), sizeof cpus, &cpus);
  });
  helper.join();
  ASSERT_EQ(sched_setaffinity(0, sizeof inherited, &inherited), 0);  // un-pin this test process
  if (report.cpu_affinity.empty()) GTEST_SKIP() << "CPU 0 cannot be pinned here: " << log.str();
  EXPECT_TRUE(ok);
  EXPECT_EQ(policy, SCHED_OTHER);
  cpu_set_t expected = inherited;
  CPU_CLR(0, &expected);
  if (CPU_COUNT(&expected) > 0) {
    EXPECT_TRUE(CPU_EQUAL(&cpus, &expected)) << "the helper should run on the inherited CPUs but CPU 0";
  } else {
    EXPECT_TRUE(CPU_ISSET(0, &cpus)) << "with no other CPU the helper must keep CPU 0";
  }
}

}  // namespace
}  // namespace exo::rt
