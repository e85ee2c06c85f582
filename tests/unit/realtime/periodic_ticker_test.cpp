#include "realtime/periodic_ticker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <thread>
#include <vector>

#include "realtime/clock.h"

namespace exo::rt {
namespace {

constexpr std::int64_t one_ms_ns = 1'000'000;

TEST(PeriodicTicker, RejectsNonPositivePeriod) {
  EXPECT_THROW(PeriodicTicker(0, now_ns()), std::invalid_argument);
  EXPECT_THROW(PeriodicTicker(-5, now_ns()), std::invalid_argument);
}

TEST(PeriodicTicker, HoldsOneMillisecondPeriodOverTwoHundredTicksWithoutDrift) {
  constexpr int tick_count = 200;
  PeriodicTicker ticker(one_ms_ns, now_ns() + one_ms_ns);
  std::vector<PeriodicTicker::Tick> ticks;
  ticks.reserve(tick_count);
  for (int i = 0; i < tick_count; ++i) {
    ticks.push_back(ticker.wait_next());
  }
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    // Absolute deadlines: tick k is due at exactly start + k·period (no accumulated sum) and is
    // never delivered before it (clock_nanosleep TIMER_ABSTIME guarantees it).
    EXPECT_EQ(ticks[k].index, k);
    EXPECT_EQ(ticks[k].scheduled_ns, ticker.start_ns() + static_cast<std::int64_t>(k) * one_ms_ns);
    EXPECT_GE(ticks[k].woke_ns, ticks[k].scheduled_ns) << "tick " << k;
  }
  const double mean_period_ns =
      static_cast<double>(ticks.back().woke_ns - ticks.front().woke_ns) / static_cast<double>(tick_count - 1);
  // mean = period + (lateness_last − lateness_first)/199: 100 µs tolerates the last wake-up
  // being ~20 ms late on this shared 2-vCPU machine.
  EXPECT_NEAR(mean_period_ns, static_cast<double>(one_ms_ns), 100'000.0);
  std::vector<std::int64_t> periods;
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    periods.push_back(ticks[k].woke_ns - ticks[k - 1].woke_ns);
  }
  std::nth_element(periods.begin(), periods.begin() + static_cast<std::ptrdiff_t>(periods.size() / 2), periods.end());
  const std::int64_t median_period_ns = periods[periods.size() / 2];
  // Consecutive wake-up latencies cancel in an absolute schedule, so the median period is the
  // period to within jitter; a relative sleep would add its whole wake-up latency (>= the 50 µs
  // default timer slack) to every period and fail this 25 µs bound.
  EXPECT_NEAR(static_cast<double>(median_period_ns), static_cast<double>(one_ms_ns), 25'000.0);
}

TEST(PeriodicTicker, CountsOverrunsAndCatchesUpWhenLate) {
  PeriodicTicker ticker(one_ms_ns, now_ns());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // Ticks 0..4 are all due after a 5 ms stall: they come back to back, each one late.
  for (std::uint64_t k = 0; k < 4; ++k) {
    const auto tick = ticker.wait_next();
    EXPECT_EQ(tick.index, k);
    EXPECT_TRUE(tick.late);
  }
  EXPECT_GE(ticker.overruns(), 4u);
}

TEST(PeriodicTicker, SkipMissedDropsDueTicksSoTheNextOneSleeps) {
  PeriodicTicker ticker(one_ms_ns, now_ns());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const std::uint64_t skipped = ticker.skip_missed();
  // At least ticks 0..4 were due after 5 ms (sleep_for never returns early).
  EXPECT_GE(skipped, 5u);
  const auto tick = ticker.wait_next();
  EXPECT_EQ(tick.index, skipped);
  EXPECT_GE(tick.woke_ns, ticker.due_ns(skipped));
}

}  // namespace
}  // namespace exo::rt
