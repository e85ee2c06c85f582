#pragma once
/// The plant's command watchdog (real time): when no new command came for `timeout_ticks`
/// periods (a dead or stalled controller, a host stall), the plant applies the safe torque until a
/// new command arrives. The command for sample j is due by tick j+1, so at tick k the newest
/// command (seq j) is k − (j+1) periods old. Pure: no clock, no I/O; one call per tick.

#include <cstdint>

#include "model/signals.h"

namespace exo {

class CommandWatchdog {
 public:
  /// `timeout_ticks` = 0 disables the watchdog.
  explicit CommandWatchdog(std::uint64_t timeout_ticks) noexcept : timeout_ticks_(timeout_ticks) {}

  /// Tick k (k >= 1): `have_command` and `newest_seq` describe the newest command the plant holds.
  /// Returns true if the plant must apply safe_torque() over the interval it integrates next.
  bool at_tick(std::uint64_t k, bool have_command, std::uint64_t newest_seq) noexcept {
    const std::uint64_t due_tick = have_command ? newest_seq + 1 : 0;
    const bool stale = timeout_ticks_ > 0 && k >= due_tick && k - due_tick >= timeout_ticks_;
    if (stale) {
      ++trips_;
      if (!engaged_) ++episodes_;
    }
    engaged_ = stale;
    return stale;
  }

  /// Zero torque: the simulated device's safe state (motors off). A real device would add its brakes.
  [[nodiscard]] static Vec2 safe_torque() noexcept { return Vec2::Zero(); }

  [[nodiscard]] bool engaged() const noexcept { return engaged_; }
  /// Ticks at which the safe torque applied.
  [[nodiscard]] std::uint64_t trips() const noexcept { return trips_; }
  /// Separate runs of such ticks.
  [[nodiscard]] std::uint64_t episodes() const noexcept { return episodes_; }
  [[nodiscard]] std::uint64_t timeout_ticks() const noexcept { return timeout_ticks_; }

 private:
  std::uint64_t timeout_ticks_;
  std::uint64_t trips_ = 0;
  std::uint64_t episodes_ = 0;
  bool engaged_ = false;
};

}  // namespace exo
