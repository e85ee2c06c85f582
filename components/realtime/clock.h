#pragma once
/// The one clock of exo's timing: CLOCK_MONOTONIC in nanoseconds (every *_ns stamp in the IDL).

#include <cstdint>
#include <ctime>

namespace exo::rt {

inline constexpr std::int64_t ns_per_s = 1'000'000'000;

/// CLOCK_MONOTONIC now, ns. Never goes back, unaffected by wall-clock changes; allocation-free.
[[nodiscard]] inline std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * ns_per_s + ts.tv_nsec;
}

}  // namespace exo::rt
