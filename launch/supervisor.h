#pragma once
/// Runs a launch plan: starts the processes (in file order, each after its start_delay_s), relays
/// their output line by line, waits until the run ends, stops the rest, leaves nothing behind.
/// One thread, one poll() loop over a signalfd and every child's stdout/stderr pipe.
///
/// The run ends when every terminal process has exited (or, with none declared, every process);
/// when a required process fails; or when the launcher receives SIGINT/SIGTERM/SIGHUP. Then the
/// remaining processes' groups get SIGINT (SIGTERM if the launcher got SIGTERM/SIGHUP), after
/// grace_period_s SIGTERM, after terminate_timeout_s SIGKILL; each further signal to the launcher
/// skips to the next step. Whatever the processes left in their groups, or orphaned to the launcher
/// (a child subreaper), gets SIGTERM then SIGKILL. Then stale Fast DDS files are removed.

#include <memory>
#include <vector>

#include "launch/console.h"
#include "launch/launch_file.h"
#include "launch/outcome.h"

namespace exo::launch {

class Supervisor {
 public:
  Supervisor(const LaunchPlan& plan, Console& console);
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  ~Supervisor();

  /// Runs to the end; returns the launcher's exit code (outcome.h). Throws std::runtime_error only
  /// if the launcher cannot set itself up (signalfd), before anything started.
  int run();

  [[nodiscard]] const std::vector<ProcessOutcome>& outcomes() const noexcept { return outcomes_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<ProcessOutcome> outcomes_;
};

}  // namespace exo::launch
