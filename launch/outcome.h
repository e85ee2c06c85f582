#pragma once
/// How each process ended, and what that means for the run (docs/launch.md "Exit status"):
///   ok       — exited 0;
///   stopped  — ended by a SIGINT/SIGTERM the launcher sent (killed by it, or exit code 128+N);
///   failed   — any other end: non-zero exit, a signal the launcher did not send, SIGKILL after the
///              grace periods (it ignored SIGINT and SIGTERM), could not start, did not exit;
///   not started — the run ended before its start_delay_s.
/// The launcher exits 1 if any process failed, else 128+N if the launcher was interrupted by signal
/// N, else 0.

#include <sys/types.h>

#include <string>
#include <vector>

namespace exo::launch {

enum class Verdict { ok, stopped, failed, not_started };

struct ProcessOutcome {
  std::string name;
  bool required = true;
  bool started = false;
  bool reaped = false;          ///< its exit status was collected
  pid_t pid = -1;
  int wait_status = 0;          ///< from waitpid(), valid if reaped
  std::string start_error;      ///< why it could not start ("" if it did or was not tried)
  unsigned long signals_sent = 0;  ///< bit N set: the launcher sent signal N to its group
  double run_time_s = 0.0;
};

[[nodiscard]] Verdict classify(const ProcessOutcome& outcome);
/// "exit 0", "exit 3", "SIGINT", "SIGKILL", "not started", "cannot start: ...", "did not exit".
[[nodiscard]] std::string describe_status(const ProcessOutcome& outcome);
[[nodiscard]] const char* to_string(Verdict verdict) noexcept;
/// `interrupt_signal`: the first signal that interrupted the launcher, 0 if none.
[[nodiscard]] int launcher_exit_code(const std::vector<ProcessOutcome>& outcomes, int interrupt_signal);
/// The final table, one string per line (header first).
[[nodiscard]] std::vector<std::string> format_table(const std::vector<ProcessOutcome>& outcomes);
/// "SIGINT" for 2.
[[nodiscard]] std::string signal_name(int signal);

[[nodiscard]] inline unsigned long signal_bit(int signal) noexcept { return 1UL << static_cast<unsigned>(signal); }

}  // namespace exo::launch
