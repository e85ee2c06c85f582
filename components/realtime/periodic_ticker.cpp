#include "realtime/periodic_ticker.h"

#include <cerrno>
#include <ctime>
#include <stdexcept>

#include "realtime/clock.h"

namespace exo::rt {

PeriodicTicker::PeriodicTicker(std::int64_t period_ns, std::int64_t start_ns) : period_ns_(period_ns), start_ns_(start_ns) {
  if (period_ns <= 0) {
    throw std::invalid_argument("period_ns: must be > 0");
  }
}

PeriodicTicker::Tick PeriodicTicker::wait_next() noexcept {
  Tick tick;
  tick.index = next_index_++;
  tick.scheduled_ns = due_ns(tick.index);
  tick.late = now_ns() > tick.scheduled_ns;
  if (tick.late) {
    ++overruns_;
  } else {
    timespec due{};
    due.tv_sec = static_cast<time_t>(tick.scheduled_ns / ns_per_s);
    due.tv_nsec = static_cast<long>(tick.scheduled_ns % ns_per_s);
    // A signal interrupts the sleep (EINTR); resume it: callers check their stop flag per tick.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr) == EINTR) {
    }
  }
  tick.woke_ns = now_ns();
  return tick;
}

std::uint64_t PeriodicTicker::skip_missed() noexcept {
  const std::int64_t now = now_ns();
  if (now <= due_ns(next_index_)) {
    return 0;
  }
  // First index whose due time is still ahead.
  const auto first_future = static_cast<std::uint64_t>((now - start_ns_) / period_ns_) + 1;
  const std::uint64_t skipped = first_future - next_index_;
  next_index_ = first_future;
  return skipped;
}

}  // namespace exo::rt
