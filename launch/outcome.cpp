#include "launch/outcome.h"

#include <signal.h>
#include <string.h>
#include <sys/wait.h>

#include <fmt/format.h>

#include <algorithm>

namespace exo::launch {

std::string signal_name(int signal) {
  const char* abbreviation = ::sigabbrev_np(signal);
  return abbreviation != nullptr ? fmt::format("SIG{}", abbreviation) : fmt::format("signal {}", signal);
}

Verdict classify(const ProcessOutcome& outcome) {
  if (!outcome.started) {
    return outcome.start_error.empty() ? Verdict::not_started : Verdict::failed;
  }
  if (!outcome.reaped) {
    return Verdict::failed;
  }
  const int status = outcome.wait_status;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    return Verdict::ok;
  }
  // Only a polite stop we asked for counts; SIGKILL means it ignored SIGINT and SIGTERM.
  const auto sent_polite = [&](int sig) { return sig != SIGKILL && (outcome.signals_sent & signal_bit(sig)) != 0; };
  if (WIFSIGNALED(status) && sent_polite(WTERMSIG(status))) {
    return Verdict::stopped;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) > 128 && sent_polite(WEXITSTATUS(status) - 128)) {
    return Verdict::stopped;  // the shell convention: exit 128+N after signal N
  }
  return Verdict::failed;
}

std::string describe_status(const ProcessOutcome& outcome) {
  if (!outcome.started) {
    return outcome.start_error.empty() ? "not started" : fmt::format("cannot start: {}", outcome.start_error);
  }
  if (!outcome.reaped) {
    return "did not exit";
  }
  if (WIFEXITED(outcome.wait_status)) {
    return fmt::format("exit {}", WEXITSTATUS(outcome.wait_status));
  }
  if (WIFSIGNALED(outcome.wait_status)) {
    return signal_name(WTERMSIG(outcome.wait_status));
  }
  return fmt::format("status {}", outcome.wait_status);
}

const char* to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::ok:
      return "ok";
    case Verdict::stopped:
      return "stopped";
    case Verdict::failed:
      return "FAILED";
    case Verdict::not_started:
      return "not started";
  }
  return "?";
}

int launcher_exit_code(const std::vector<ProcessOutcome>& outcomes, int interrupt_signal) {
  const bool any_failed = std::any_of(outcomes.begin(), outcomes.end(),
                                      [](const ProcessOutcome& o) { return classify(o) == Verdict::failed; });
  if (any_failed) {
    return 1;
  }
  return interrupt_signal != 0 ? 128 + interrupt_signal : 0;
}

std::vector<std::string> format_table(const std::vector<ProcessOutcome>& outcomes) {
  std::size_t name_width = 7;     // "process"
  std::size_t status_width = 6;   // "status"
  for (const auto& o : outcomes) {
    name_width = std::max(name_width, o.name.size());
    status_width = std::max(status_width, describe_status(o).size());
  }
  std::vector<std::string> lines;
  lines.push_back(fmt::format("{:<{}}  {:>7}  {:<{}}  {:>10}  {}", "process", name_width, "pid", "status",
                              status_width, "run time", "result"));
  for (const auto& o : outcomes) {
    const std::string pid = o.started ? std::to_string(o.pid) : "-";
    const std::string run_time = o.started ? fmt::format("{:.3f} s", o.run_time_s) : "-";
    std::string result = to_string(classify(o));
    if (!o.required) {
      result += " (optional)";
    }
    lines.push_back(fmt::format("{:<{}}  {:>7}  {:<{}}  {:>10}  {}", o.name, name_width, pid, describe_status(o),
                                status_width, run_time, result));
  }
  return lines;
}

}  // namespace exo::launch
