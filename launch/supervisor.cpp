#include "launch/supervisor.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <dirent.h>
#include <fstream>
#include <stdexcept>
#include <string>

#include "launch/host.h"
#include "launch/line_splitter.h"
#include "safety/estop_command.h"
#include "shm_cleanup/shm_cleanup.h"
#include "launch/unique_fd.h"

namespace exo::launch {
namespace {

using Clock = std::chrono::steady_clock;

enum class Phase { pending, running, exited };
enum class StopReason { none, normal_end, failure, interrupted };

/// The stop sequence; the wait after SIGKILL only bounds how long a process stuck in the kernel
/// can hold the launcher (5 s: far beyond any exit after SIGKILL that is not a kernel hang).
constexpr std::array<int, 3> kStopSignals{SIGINT, SIGTERM, SIGKILL};
constexpr double kAfterKillWait_s = 5.0;
/// How long the launcher waits for output still in flight once every process has gone.
constexpr double kFinalDrain_s = 0.5;
constexpr std::size_t kReadChunkBytes = 64 * 1024;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double seconds_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

struct Child {
  const ProcessSpec* spec = nullptr;
  std::unique_ptr<Host> host;
  std::size_t index = 0;
  Phase phase = Phase::pending;
  UniqueFd out;
  UniqueFd err;
  LineSplitter out_lines;
  LineSplitter err_lines;
  Clock::time_point started_at{};
  ProcessOutcome outcome;
};

/// Parent pid from /proc/<pid>/stat ("pid (comm) state ppid ..."; comm may hold spaces).
pid_t parent_of(std::string_view pid) {
  std::ifstream stat(fmt::format("/proc/{}/stat", pid));
  std::string text;
  std::getline(stat, text);
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos || close + 4 >= text.size()) {
    return -1;
  }
  const char* fields = text.c_str() + close + 4;  // past ") S "
  return static_cast<pid_t>(std::strtol(fields, nullptr, 10));
}

/// Processes whose parent is the launcher: orphans re-parented to it as the child subreaper.
std::vector<pid_t> children_of_launcher() {
  std::vector<pid_t> pids;
  const pid_t self = ::getpid();
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) {
    return pids;
  }
  while (const dirent* entry = ::readdir(proc)) {
    const std::string_view name = entry->d_name;
    if (name.empty() || name.find_first_not_of("0123456789") != std::string_view::npos) {
      continue;
    }
    if (parent_of(name) == self) {
      pids.push_back(static_cast<pid_t>(std::strtol(entry->d_name, nullptr, 10)));
    }
  }
  ::closedir(proc);
  return pids;
}

}  // namespace

struct Supervisor::Impl {
  Impl(const LaunchPlan& launch_plan, Console& out) : plan(launch_plan), console(out) {}

  const LaunchPlan& plan;
  Console& console;
  std::vector<Child> children;
  UniqueFd signal_fd;
  std::vector<char> read_buffer = std::vector<char>(kReadChunkBytes);
  sigset_t previous_mask{};
  bool mask_changed = false;

  Clock::time_point run_start{};
  StopReason stop_reason = StopReason::none;
  std::string stop_detail;
  std::size_t stop_stage = 0;
  Clock::time_point stage_deadline{};
  int interrupt_signal = 0;
  bool finished = false;
  bool gave_up = false;
  bool services_stopping = false;  ///< the services got their first stop signal

  // The operator's e-stop (plan.estop): commands typed on stdin, each run as an optional child.
  bool operator_input = false;        ///< stdin is read for e-stop commands
  LineSplitter operator_lines{256};   ///< a longer line is no command
  std::deque<ProcessSpec> estop_runs;  ///< the specs of the e-stop children (stable addresses)

  // --- set-up -------------------------------------------------------------------------------

  void install_signals() {
    // SIGINT/SIGTERM are always ours, even if the shell started us with them ignored (a
    // background job); SIGHUP only if it is not ignored (nohup).
    struct sigaction current {};
    ::sigaction(SIGHUP, nullptr, &current);
    const bool hup_ignored = current.sa_handler == SIG_IGN;
    sigset_t handled;
    sigemptyset(&handled);
    sigaddset(&handled, SIGINT);
    sigaddset(&handled, SIGTERM);
    sigaddset(&handled, SIGCHLD);
    if (!hup_ignored) {
      sigaddset(&handled, SIGHUP);
    }
    if (::sigprocmask(SIG_BLOCK, &handled, &previous_mask) != 0) {
      throw std::runtime_error(fmt::format("sigprocmask: {}", std::strerror(errno)));
    }
    mask_changed = true;
    for (const int sig : {SIGINT, SIGTERM}) {
      ::signal(sig, SIG_DFL);  // blocked, so delivered to the signalfd, never acted on
    }
    ::signal(SIGPIPE, SIG_IGN);  // a closed stdout must not kill the launcher mid-run
    signal_fd.reset(::signalfd(-1, &handled, SFD_CLOEXEC | SFD_NONBLOCK));
    if (!signal_fd.valid()) {
      throw std::runtime_error(fmt::format("signalfd: {}", std::strerror(errno)));
    }
  }

  // --- the loop -----------------------------------------------------------------------------

  int run(std::vector<ProcessOutcome>& outcomes) {
    install_signals();
    if (::prctl(PR_SET_CHILD_SUBREAPER, 1) != 0) {
      console.warning(fmt::format("cannot become child subreaper ({}): orphans of the processes are not tracked",
                                  std::strerror(errno)));
    }
    for (std::size_t i = 0; i < plan.processes.size(); ++i) {
      Child child;
      child.spec = &plan.processes[i];
      child.host = make_host(plan, child.spec->host);
      child.index = i;
      child.outcome.name = child.spec->name;
      child.outcome.required = child.spec->required;
      children.push_back(std::move(child));
    }
    const timespec shm_reference = shm::file_clock_now();
    run_start = Clock::now();
    if (plan.estop) {
      operator_input = true;
      console.info(fmt::format("e-stop: {} (runs: {})", estop_command_help, plan.estop->command));
    }
    console.info(fmt::format("run '{}' ({}): {} process(es); the run ends when {}", plan.name, plan.source_path,
                             children.size(),
                             plan.has_terminal_process() ? "every terminal process has exited"
                                                         : "every process has exited"));
    while (true) {
      const Clock::time_point now = Clock::now();
      if (stop_reason == StopReason::none) {
        start_due(now);
      }
      evaluate();
      if (finished) {
        break;
      }
      escalate_if_due(now);
      if (finished) {
        break;
      }
      wait_for_events(poll_timeout_ms(Clock::now()));
    }
    const Clock::time_point run_end = Clock::now();
    sweep_leftovers();
    drain_until_closed(kFinalDrain_s);
    for (auto& child : children) {
      close_output(child);
    }
    if (plan.shutdown.clean_shm) {
      report_shm(shm::remove_stale_fastdds_files(shm::CleanupOptions{"/dev/shm", shm_reference, true, {}}));
    }
    outcomes.clear();
    for (const auto& child : children) {
      outcomes.push_back(child.outcome);
    }
    const int exit_code = launcher_exit_code(outcomes, interrupt_signal);
    console.info(fmt::format("run '{}' ended after {:.3f} s: {}", plan.name, seconds_between(run_start, run_end),
                             end_reason()));
    for (const auto& line : format_table(outcomes)) {
      console.info(line);
    }
    console.info(fmt::format("exit code {}", exit_code));
    return exit_code;
  }

  [[nodiscard]] std::string end_reason() const {
    switch (stop_reason) {
      case StopReason::none:
        return "every process exited";
      case StopReason::normal_end:
        return "every terminal process exited";
      case StopReason::failure:
        return stop_detail;
      case StopReason::interrupted:
        return fmt::format("interrupted by {}", signal_name(interrupt_signal));
    }
    return "?";
  }

  void start_due(Clock::time_point now) {
    for (auto& child : children) {
      if (stop_reason != StopReason::none) {
        return;  // a failed start stopped the run
      }
      if (child.phase != Phase::pending || now < run_start + seconds(child.spec->start_delay_s)) {
        continue;
      }
      start(child);
    }
  }

  void start(Child& child) {
    try {
      StartedProcess started = child.host->start(*child.spec);
      child.phase = Phase::running;
      child.started_at = Clock::now();
      child.out = std::move(started.stdout_fd);
      child.err = std::move(started.stderr_fd);
      child.outcome.started = true;
      child.outcome.pid = started.pid;
      console.info(fmt::format("started {} (pid {}{})", child.spec->name, started.pid,
                               child.spec->role == ProcessRole::terminal ? ", terminal" : ""));
    } catch (const StartError& error) {
      child.phase = Phase::exited;
      child.outcome.start_error = error.what();
      console.warning(fmt::format("cannot start {}: {}", child.spec->name, error.what()));
      on_failure(child);
    }
  }

  void on_failure(const Child& child) {
    if (!child.spec->required) {
      console.warning(fmt::format("{} (required: false) failed; the run goes on", child.spec->name));
      return;
    }
    if (stop_reason == StopReason::none) {
      begin_stop(StopReason::failure, 0, fmt::format("required process '{}' failed", child.spec->name));
    }
  }

  [[nodiscard]] static bool is_service(const Child& c) { return c.spec->role == ProcessRole::service; }
  [[nodiscard]] bool others_running() const {
    return std::any_of(children.begin(), children.end(),
                       [](const Child& c) { return c.phase == Phase::running && !is_service(c); });
  }

  void evaluate() {
    const auto count = [&](auto&& predicate) {
      return std::count_if(children.begin(), children.end(), predicate);
    };
    const auto running = count([](const Child& c) { return c.phase == Phase::running; });
    if (stop_reason != StopReason::none) {
      // The services (the discovery server) outlive the others: their stop sequence starts over
      // once the last other process has exited.
      if (!services_stopping && !others_running() && running > 0) {
        stop_stage = 0;
        send_stage_signal();
      }
      finished = running == 0 || gave_up;
      return;
    }
    // A service never ends the run, nor keeps it going.
    const auto not_exited = count([](const Child& c) { return c.phase != Phase::exited && !is_service(c); });
    const auto services_running = count([](const Child& c) { return c.phase == Phase::running && is_service(c); });
    if (plan.has_terminal_process()) {
      const auto terminal_left = count([](const Child& c) {
        return c.spec->role == ProcessRole::terminal && c.phase != Phase::exited;
      });
      if (terminal_left == 0) {
        if (not_exited == 0 && services_running == 0) {
          finished = true;
        } else {
          begin_stop(StopReason::normal_end, 0, "");
          finished = count([](const Child& c) { return c.phase == Phase::running; }) == 0;
        }
      }
      return;
    }
    if (not_exited == 0 && services_running > 0) {
      begin_stop(StopReason::normal_end, 0, "");
      return;
    }
    finished = not_exited == 0;
  }

  void begin_stop(StopReason reason, std::size_t first_stage, std::string detail) {
    stop_reason = reason;
    stop_detail = std::move(detail);
    stop_stage = first_stage;
    std::vector<std::string> canceled;
    for (auto& child : children) {
      if (child.phase == Phase::pending) {
        child.phase = Phase::exited;  // never started: "not started"
        canceled.push_back(child.spec->name);
      }
    }
    const char* why = reason == StopReason::normal_end    ? "every terminal process exited"
                      : reason == StopReason::interrupted ? "interrupted"
                                                          : "a required process failed";
    console.info(fmt::format("{}: stopping the others{}", why,
                             canceled.empty() ? "" : fmt::format(" (not starting: {})", fmt::join(canceled, ", "))));
    send_stage_signal();
  }

  [[nodiscard]] double stage_wait_s() const {
    switch (stop_stage) {
      case 0:
        return plan.shutdown.grace_period_s;
      case 1:
        return plan.shutdown.terminate_timeout_s;
      default:
        return kAfterKillWait_s;
    }
  }

  void send_stage_signal() {
    const int sig = kStopSignals.at(stop_stage);
    std::vector<std::string> targets;
    const bool hold_services = others_running();
    services_stopping = services_stopping || !hold_services;
    for (auto& child : children) {
      if (is_service(child) && hold_services) {
        continue;  // stopped after the others (evaluate())
      }
      if (child.phase == Phase::running) {
        child.host->signal_group(child.outcome.pid, sig);
        child.outcome.signals_sent |= signal_bit(sig);
        targets.push_back(child.spec->name);
      } else if (child.outcome.started) {
        child.host->signal_group(child.outcome.pid, sig);  // what it left in its group, if anything
      }
    }
    stage_deadline = Clock::now() + seconds(stage_wait_s());
    if (!targets.empty()) {
      console.info(fmt::format("sent {} to {}{}", signal_name(sig), fmt::join(targets, ", "),
                               sig == SIGKILL ? "" : fmt::format(" (next step in {:g} s)", stage_wait_s())));
    }
  }

  void escalate_if_due(Clock::time_point now) {
    if (stop_reason == StopReason::none || now < stage_deadline) {
      return;
    }
    if (stop_stage + 1 < kStopSignals.size()) {
      ++stop_stage;
      send_stage_signal();
      return;
    }
    for (const auto& child : children) {
      if (child.phase == Phase::running) {
        console.warning(fmt::format("{} (pid {}) did not exit {:g} s after SIGKILL", child.spec->name,
                                    child.outcome.pid, kAfterKillWait_s));
      }
    }
    gave_up = true;
    finished = true;
  }

  void on_interrupt(int sig) {
    if (interrupt_signal == 0) {
      interrupt_signal = sig;
    }
    if (stop_reason == StopReason::none) {
      console.info(fmt::format("received {}", signal_name(sig)));
      begin_stop(StopReason::interrupted, sig == SIGINT ? 0 : 1, "");
      return;
    }
    if (stop_stage + 1 < kStopSignals.size()) {
      console.info(fmt::format("received {} again: next step now", signal_name(sig)));
      ++stop_stage;
      send_stage_signal();
    }
  }

  [[nodiscard]] int poll_timeout_ms(Clock::time_point now) const {
    Clock::time_point wake = now + std::chrono::seconds(1);  // a cap only; events wake us anyway
    if (stop_reason == StopReason::none) {
      for (const auto& child : children) {
        if (child.phase == Phase::pending) {
          wake = std::min(wake, run_start + seconds(child.spec->start_delay_s));
        }
      }
    } else {
      wake = std::min(wake, stage_deadline);
    }
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(wake - now).count();
    return static_cast<int>(std::clamp<long long>(ms, 0, 1000));
  }

  // --- events -------------------------------------------------------------------------------

  void wait_for_events(int timeout_ms) {
    std::vector<pollfd> fds{{signal_fd.get(), POLLIN, 0}};
    std::vector<std::pair<Child*, Stream>> owners{{nullptr, Stream::out}};
    for (auto& child : children) {
      if (child.out.valid()) {
        fds.push_back({child.out.get(), POLLIN, 0});
        owners.emplace_back(&child, Stream::out);
      }
      if (child.err.valid()) {
        fds.push_back({child.err.get(), POLLIN, 0});
        owners.emplace_back(&child, Stream::err);
      }
    }
    // stdin last: reading it may add a child, after the loop over `owners` below.
    const bool poll_input = operator_input && in_foreground();
    if (poll_input) {
      fds.push_back({STDIN_FILENO, POLLIN, 0});
    }
    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0 && errno != EINTR) {
      throw std::runtime_error(fmt::format("poll: {}", std::strerror(errno)));
    }
    if (ready > 0) {
      for (std::size_t i = 1; i < owners.size(); ++i) {
        if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
          read_output(*owners[i].first, owners[i].second, false);
        }
      }
      if ((fds[0].revents & POLLIN) != 0) {
        read_signals();
      }
      if (poll_input && (fds.back().revents & (POLLIN | POLLHUP | POLLERR | POLLNVAL)) != 0) {
        read_operator_input();
      }
    }
    reap();
  }

  /// A background launcher must not read its terminal (SIGTTIN would stop it).
  [[nodiscard]] static bool in_foreground() {
    return ::isatty(STDIN_FILENO) == 0 || ::tcgetpgrp(STDIN_FILENO) == ::getpgrp();
  }

  void read_operator_input() {
    std::array<char, 256> bytes{};
    const ssize_t got = ::read(STDIN_FILENO, bytes.data(), bytes.size());
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) {
      return;
    }
    if (got <= 0) {
      operator_input = false;
      console.info("e-stop: end of stdin, no more commands read");
      return;
    }
    operator_lines.feed(std::string_view(bytes.data(), static_cast<std::size_t>(got)),
                        [&](std::string_view line) { on_operator_line(line); });
  }

  void on_operator_line(std::string_view line) {
    const std::optional<EStopAction> action = parse_estop_command(line);
    if (!action) {
      if (line.find_first_not_of(" \t") != std::string_view::npos) {
        console.warning(fmt::format("e-stop: unknown command '{}' ({})", line, estop_command_help));
      }
      return;
    }
    if (stop_reason != StopReason::none) {
      console.warning(fmt::format("e-stop: the run is stopping, {} not sent", to_string(*action)));
      return;
    }
    ProcessSpec spec = *plan.estop;
    spec.name = fmt::format("{}-{}", plan.estop->name, estop_runs.size() + 1);
    spec.key_path = "estop";
    spec.args.emplace_back(to_string(*action));
    spec.args.emplace_back("--reason");
    spec.args.emplace_back("exo-launch: operator at the launcher's terminal");
    estop_runs.push_back(std::move(spec));
    console.info(fmt::format("e-stop: {} requested: running {}", to_string(*action), estop_runs.back().name));
    Child child;
    child.spec = &estop_runs.back();
    child.host = make_host(plan, child.spec->host);
    child.index = children.size();
    child.outcome.name = child.spec->name;
    child.outcome.required = false;
    children.push_back(std::move(child));
    start(children.back());
  }

  void read_signals() {
    signalfd_siginfo info{};
    while (::read(signal_fd.get(), &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
      const int sig = static_cast<int>(info.ssi_signo);
      if (sig != SIGCHLD) {
        on_interrupt(sig);
      }
    }
  }

  /// Reads what is available; `until_empty` keeps reading until the pipe has nothing more.
  void read_output(Child& child, Stream stream, bool until_empty) {
    UniqueFd& fd = stream == Stream::out ? child.out : child.err;
    LineSplitter& lines = stream == Stream::out ? child.out_lines : child.err_lines;
    std::vector<char>& buffer = read_buffer;
    const auto emit = [&](std::string_view line) { console.child_line(child.spec->name, child.index, stream, line); };
    while (fd.valid()) {
      const ssize_t got = ::read(fd.get(), buffer.data(), buffer.size());
      if (got > 0) {
        lines.feed(std::string_view(buffer.data(), static_cast<std::size_t>(got)), emit);
        console.flush();
        if (!until_empty) {
          return;
        }
        continue;
      }
      if (got < 0 && errno == EINTR) {
        continue;
      }
      if (got < 0 && errno == EAGAIN) {
        return;
      }
      lines.flush(emit);  // end of file (or an error): flush the partial line
      console.flush();
      fd.reset();
    }
  }

  void close_output(Child& child) {
    for (const Stream stream : {Stream::out, Stream::err}) {
      read_output(child, stream, true);
      LineSplitter& lines = stream == Stream::out ? child.out_lines : child.err_lines;
      lines.flush([&](std::string_view line) { console.child_line(child.spec->name, child.index, stream, line); });
      console.flush();
      (stream == Stream::out ? child.out : child.err).reset();
    }
  }

  void reap() {
    int status = 0;
    pid_t pid = 0;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      const auto found = std::find_if(children.begin(), children.end(), [&](const Child& c) {
        return c.phase == Phase::running && c.outcome.pid == pid;
      });
      if (found == children.end()) {
        continue;  // an orphan re-parented to us (subreaper): reaped, nothing to report
      }
      Child& child = *found;
      // Its own last output is already in the pipes: relay it before the exit line.
      read_output(child, Stream::out, true);
      read_output(child, Stream::err, true);
      child.phase = Phase::exited;
      child.outcome.reaped = true;
      child.outcome.wait_status = status;
      child.outcome.run_time_s = seconds_between(child.started_at, Clock::now());
      const Verdict verdict = classify(child.outcome);
      console.info(fmt::format("{} exited: {} after {:.3f} s{}", child.spec->name, describe_status(child.outcome),
                               child.outcome.run_time_s, verdict == Verdict::failed ? " (FAILED)" : ""));
      if (verdict == Verdict::failed) {
        on_failure(child);
      }
    }
  }

  // --- the end ------------------------------------------------------------------------------

  /// What the processes left: members of their groups, and orphans re-parented to the launcher.
  void sweep_leftovers() {
    const auto leftovers = [&] {
      std::vector<pid_t> groups;
      for (const auto& child : children) {
        if (child.outcome.started && child.phase == Phase::exited &&
            (::kill(-child.outcome.pid, 0) == 0 || errno == EPERM)) {
          groups.push_back(child.outcome.pid);
        }
      }
      std::vector<pid_t> orphans = children_of_launcher();
      std::erase_if(orphans, [&](pid_t pid) {
        return std::any_of(children.begin(), children.end(), [&](const Child& c) {
          return c.phase == Phase::running && c.outcome.pid == pid;  // one we gave up on
        });
      });
      return std::pair{groups, orphans};
    };
    auto [groups, orphans] = leftovers();
    if (groups.empty() && orphans.empty()) {
      return;
    }
    std::vector<std::string> owners;
    for (const auto& child : children) {
      if (std::find(groups.begin(), groups.end(), child.outcome.pid) != groups.end()) {
        owners.push_back(child.spec->name);
      }
    }
    console.info(fmt::format("stopping what the processes left behind: process groups of [{}], {} orphan(s)",
                             fmt::join(owners, ", "), orphans.size()));
    for (const int sig : {SIGTERM, SIGKILL}) {
      for (const pid_t group : groups) {
        ::kill(-group, sig);
      }
      for (const pid_t orphan : orphans) {
        ::kill(orphan, sig);
        ::kill(-orphan, sig);  // its own group, if it made one (setsid)
      }
      const Clock::time_point deadline =
          Clock::now() + seconds(sig == SIGTERM ? plan.shutdown.terminate_timeout_s : kAfterKillWait_s);
      while (Clock::now() < deadline) {
        wait_for_events(20);  // wakes on SIGCHLD; keeps relaying output so nobody blocks on a pipe
        std::tie(groups, orphans) = leftovers();
        if (groups.empty() && orphans.empty()) {
          return;
        }
      }
    }
    console.warning(fmt::format("{} leftover process(es) did not exit after SIGKILL", groups.size() + orphans.size()));
  }

  /// Relays output until every pipe is closed or `budget_s` has passed.
  void drain_until_closed(double budget_s) {
    const Clock::time_point deadline = Clock::now() + seconds(budget_s);
    while (true) {
      const bool open = std::any_of(children.begin(), children.end(),
                                    [](const Child& c) { return c.out.valid() || c.err.valid(); });
      const auto left_ms = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (!open || left_ms <= 0) {
        return;
      }
      std::vector<pollfd> fds;
      std::vector<std::pair<Child*, Stream>> owners;
      for (auto& child : children) {
        if (child.out.valid()) {
          fds.push_back({child.out.get(), POLLIN, 0});
          owners.emplace_back(&child, Stream::out);
        }
        if (child.err.valid()) {
          fds.push_back({child.err.get(), POLLIN, 0});
          owners.emplace_back(&child, Stream::err);
        }
      }
      if (::poll(fds.data(), fds.size(), static_cast<int>(left_ms)) <= 0) {
        return;
      }
      for (std::size_t i = 0; i < fds.size(); ++i) {
        if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
          read_output(*owners[i].first, owners[i].second, true);
        }
      }
    }
  }

  void report_shm(const shm::CleanupResult& result) {
    constexpr std::size_t kNamesShown = 8;
    if (!result.removed.empty()) {
      const std::size_t shown = std::min(result.removed.size(), kNamesShown);
      console.info(fmt::format(
          "removed {} stale Fast DDS shared-memory file(s) from /dev/shm ({} in use by live processes kept): {}{}",
          result.removed.size(), result.in_use.size(),
          fmt::join(result.removed.begin(), result.removed.begin() + static_cast<std::ptrdiff_t>(shown), " "),
          shown < result.removed.size() ? " ..." : ""));
    }
    for (const auto& failure : result.failed) {
      console.warning(fmt::format("cannot remove /dev/shm/{}", failure));
    }
  }
};

Supervisor::Supervisor(const LaunchPlan& plan, Console& console) : impl_(std::make_unique<Impl>(plan, console)) {}

Supervisor::~Supervisor() {
  if (impl_ && impl_->mask_changed) {
    ::sigprocmask(SIG_SETMASK, &impl_->previous_mask, nullptr);
  }
}

int Supervisor::run() { return impl_->run(outcomes_); }

}  // namespace exo::launch
