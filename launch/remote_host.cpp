#include "launch/remote_host.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

namespace exo::launch {
namespace {

/// The remote side of every process (remote_host.h): $1 the working directory, $2 the seconds
/// between SIGTERM and SIGKILL once ssh is gone, then the command (`env K=V ... PROGRAM ARGS`).
/// A background job of a non-interactive sh has stdin /dev/null, hence the copy on fd 3, and
/// SIGINT and SIGQUIT ignored, hence `env --default-signal=INT,QUIT` (GNU coreutils >= 8.31) in
/// the command: the process starts with the default dispositions, as a local one does. SIGPIPE
/// is ignored: once ssh is gone its output pipes are closed, and the process must still get
/// through its SIGTERM shutdown (which prints, and removes its Fast DDS files) instead of dying
/// at its next line.
constexpr std::string_view kRemoteWrapper = R"sh(d=$1; k=$2; shift 2
cd "$d" || { echo "exo-launch: cannot change to $d on $(uname -n)" >&2; exit 126; }
exec 3<&0
setsid "$@" < /dev/null 3<&- &
p=$!
echo "exo-launch: remote pid $p (its own process group) on $(uname -n)" >&2
(while read -r s; do case $s in INT|TERM|KILL) kill -s "$s" -- "-$p";; esac; done
 kill -s TERM -- "-$p"; sleep "$k"; kill -s KILL -- "-$p") <&3 > /dev/null 2>&1 &
w=$!
exec 3<&-
wait "$p"; r=$?
kill "$w" 2> /dev/null
exit $r)sh";

/// The pre-flight: the working directories (before --), then the commands. One line per finding,
/// and one "host" line of what the host offers a real-time process and its clock (reported, not judged).
constexpr std::string_view kPreflightScript = R"sh(command -v setsid > /dev/null 2>&1 || echo nosetsid
echo "host uid=$(id -u 2>/dev/null || echo ?) rtprio=$(ulimit -r 2>/dev/null || echo ?)\
 memlock=$(ulimit -l 2>/dev/null || echo ?)\
 clocksource=$(cat /sys/devices/system/clocksource/clocksource0/current_clocksource 2>/dev/null || echo ?)\
 ntp_synchronized=$(timedatectl show -p NTPSynchronized --value 2>/dev/null || echo unknown)\
 boot_id=$(cat /proc/sys/kernel/random/boot_id 2>/dev/null || echo ?)"
env --default-signal=INT,QUIT --ignore-signal=PIPE true > /dev/null 2>&1 || echo noenvdefault
while [ "$1" != -- ]; do [ -d "$1" ] || echo "nodir $1"; shift; done; shift
for c do
  if [ ! -e "$c" ]; then echo "missing $c"
  elif [ -d "$c" ] || [ ! -x "$c" ]; then echo "notexec $c"
  else case ${c##*/} in exo-*) echo "version $c $("$c" --version 2>&1 < /dev/null | head -n 1)";; esac
  fi
done
echo done)sh";

/// The pre-flight's bound: ssh's ConnectTimeout plus a few --version calls.
constexpr double kPreflightTimeout_s = 30.0;

std::string remote_working_dir(const HostSpec& host, const ProcessSpec& spec) {
  if (spec.working_dir.empty()) {
    return host.working_dir;
  }
  if (spec.working_dir.front() == '/') {
    return spec.working_dir;
  }
  return (std::filesystem::path(host.working_dir) / spec.working_dir).lexically_normal().string();
}

/// The program's path on the host: a command without '/' is in the host's bin_dir; a relative
/// path is relative to the process's working directory there.
std::string remote_program(const HostSpec& host, const ProcessSpec& spec) {
  if (spec.command.find('/') == std::string::npos) {
    return (std::filesystem::path(host.bin_dir) / spec.command).string();
  }
  if (spec.command.front() == '/') {
    return spec.command;
  }
  return (std::filesystem::path(remote_working_dir(host, spec)) / spec.command).lexically_normal().string();
}

std::string remote_command(const HostSpec& host, const ProcessSpec& spec) {
  std::vector<std::string> words{"sh", "-c", std::string(kRemoteWrapper), "exo-launch-remote",
                                 remote_working_dir(host, spec), std::to_string(kRemoteKillAfter_s), "env",
                                 "--default-signal=INT,QUIT", "--ignore-signal=PIPE"};
  for (const auto& [key, value] : host.env) {
    words.push_back(fmt::format("{}={}", key, value));
  }
  for (const auto& [key, value] : spec.env) {
    words.push_back(fmt::format("{}={}", key, value));
  }
  words.push_back(remote_program(host, spec));
  words.insert(words.end(), spec.args.begin(), spec.args.end());
  return shell_join(words);
}

std::string ssh_executable(std::string& why) {
  const char* path = std::getenv("PATH");
  std::string found = find_executable("ssh", "", path != nullptr ? path : "/usr/bin:/bin", why);
  if (found.empty()) {
    why = "the OpenSSH client 'ssh' is not found on PATH (install openssh-client)";
  }
  return found;
}

std::string describe(const HostSpec& host) {
  return fmt::format("host '{}' ({}@{}:{})", host.name, host.user, host.address, host.port);
}

class RemoteHost final : public Host {
 public:
  explicit RemoteHost(const HostSpec& host) : host_(host) {}

  [[nodiscard]] std::string name() const override { return host_.name; }

  /// The pre-flight checks the host (preflight_remote_hosts): nothing to check here.
  [[nodiscard]] std::vector<SpecProblem> check(const ProcessSpec& /*spec*/) const override { return {}; }

  StartedProcess start(const ProcessSpec& spec) override {
    std::string why;
    const std::string ssh = ssh_executable(why);
    if (ssh.empty()) {
      throw StartError(why);
    }
    StartedProcess started = spawn({ssh, ssh_argv(host_, remote_command(host_, spec)), {}, "", true});
    stdin_[started.pid] = std::move(started.stdin_fd);
    return started;
  }

  /// The signal goes to the remote wrapper as a line on ssh's stdin. After SIGKILL the pipe is
  /// closed too: the wrapper's end-of-file rule then holds even if the line were lost.
  bool signal_group(pid_t pgid, int signal) override {
    const auto found = stdin_.find(pgid);
    if (found == stdin_.end() || !found->second.valid()) {
      return false;
    }
    const char* line = signal == SIGINT ? "INT\n" : signal == SIGTERM ? "TERM\n" : "KILL\n";
    const std::size_t length = std::strlen(line);
    ssize_t wrote = 0;
    do {
      wrote = ::write(found->second.get(), line, length);
    } while (wrote < 0 && errno == EINTR);
    if (signal == SIGKILL || wrote != static_cast<ssize_t>(length)) {
      found->second.reset();  // ssh is gone (EPIPE), or this was the last step
    }
    return wrote == static_cast<ssize_t>(length);
  }

  [[nodiscard]] std::string command_line(const ProcessSpec& spec) const override {
    return shell_join(ssh_argv(host_, remote_command(host_, spec)));
  }

 private:
  const HostSpec& host_;
  std::map<pid_t, UniqueFd> stdin_;  ///< the write end of each started ssh's stdin
};

struct Captured {
  bool timed_out = false;
  int wait_status = 0;
  std::string out;
  std::string err;
};

/// Runs argv (stdin /dev/null) to its end or `timeout_s`, keeping its output.
Captured run_captured(const std::string& executable, const std::vector<std::string>& argv, double timeout_s) {
  StartedProcess started = spawn({executable, argv, {}, "", false});
  Captured result;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::array<char, 4096> buffer{};
  while (started.stdout_fd.valid() || started.stderr_fd.valid()) {
    const auto left_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left_ms <= 0) {
      result.timed_out = true;
      break;
    }
    std::vector<pollfd> fds;
    for (const UniqueFd* fd : {&started.stdout_fd, &started.stderr_fd}) {
      fds.push_back({fd->valid() ? fd->get() : -1, POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), static_cast<int>(left_ms)) < 0 && errno != EINTR) {
      break;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      UniqueFd& fd = i == 0 ? started.stdout_fd : started.stderr_fd;
      if (!fd.valid() || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) {
        continue;
      }
      const ssize_t got = ::read(fd.get(), buffer.data(), buffer.size());
      if (got > 0) {
        (i == 0 ? result.out : result.err).append(buffer.data(), static_cast<std::size_t>(got));
      } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
        fd.reset();
      }
    }
  }
  if (result.timed_out) {
    ::kill(-started.pid, SIGKILL);
  }
  while (::waitpid(started.pid, &result.wait_status, 0) < 0 && errno == EINTR) {
  }
  return result;
}

std::string last_line(const std::string& text) {
  std::string trimmed = text;
  while (!trimmed.empty() && (trimmed.back() == '\n' || trimmed.back() == '\r')) {
    trimmed.pop_back();
  }
  const std::size_t newline = trimmed.rfind('\n');
  return newline == std::string::npos ? trimmed : trimmed.substr(newline + 1);
}

/// Why ssh could not log in, in the operator's terms.
std::string login_failure(const HostSpec& host, const Captured& run) {
  const std::string said = last_line(run.err);
  const std::string known_hosts = host.known_hosts_file.empty() ? "~/.ssh/known_hosts" : host.known_hosts_file;
  if (run.err.find("Permission denied") != std::string::npos) {
    return fmt::format(
        "ssh refused the key {} for user '{}' on {} ({}): add {}.pub to ~{}/.ssh/authorized_keys there "
        "(BatchMode: no password is asked)",
        host.identity_file, host.user, describe(host), said, host.identity_file, host.user);
  }
  if (run.err.find("Host key verification failed") != std::string::npos ||
      run.err.find("REMOTE HOST IDENTIFICATION HAS CHANGED") != std::string::npos) {
    return fmt::format(
        "the host key of {} is not the one in {} (StrictHostKeyChecking={}): check its fingerprint, then "
        "add it (ssh-keyscan -p {} {} >> {}), or set host_key_checking: accept-new for a first contact",
        describe(host), known_hosts, host.host_key_checking, host.port, host.address, known_hosts);
  }
  return fmt::format("ssh cannot reach {}: {}", describe(host), said.empty() ? "no message" : said);
}

}  // namespace

std::unique_ptr<Host> make_remote_host(const HostSpec& host) { return std::make_unique<RemoteHost>(host); }

std::vector<std::string> ssh_argv(const HostSpec& host, const std::string& remote_command) {
  std::vector<std::string> argv{"ssh",
                                "-o", "BatchMode=yes",
                                "-o", fmt::format("StrictHostKeyChecking={}", host.host_key_checking)};
  if (!host.known_hosts_file.empty()) {
    argv.insert(argv.end(), {"-o", fmt::format("UserKnownHostsFile={}", host.known_hosts_file)});
  }
  argv.insert(argv.end(), {"-o", "IdentitiesOnly=yes", "-i", host.identity_file,
                           "-o", "ConnectTimeout=10",
                           "-o", "ServerAliveInterval=5", "-o", "ServerAliveCountMax=3",
                           "-o", "LogLevel=ERROR",
                           "-p", std::to_string(host.port), "-l", host.user, "-T", "--", host.address,
                           remote_command});
  return argv;
}

namespace {

/// One line of what `host` offers: real-time rights (root, or the RLIMIT_RTPRIO and RLIMIT_MEMLOCK
/// its processes get), its clock source and NTP state, and whether it shares this host's clock
/// (the same boot id: hop latencies are then exact, docs/dds.md "Clocks across hosts").
void print_host_report(const HostSpec& host, const std::string& fields) {
  std::map<std::string, std::string> f;
  std::istringstream words(fields);
  for (std::string word; words >> word;) {
    const std::size_t eq = word.find('=');
    if (eq != std::string::npos) f[word.substr(0, eq)] = word.substr(eq + 1);
  }
  std::string own_boot;
  std::ifstream("/proc/sys/kernel/random/boot_id") >> own_boot;
  const std::string rt = f["uid"] == "0" ? "root (SCHED_FIFO and mlock allowed)"
                                         : fmt::format("rtprio {}, memlock {}", f["rtprio"], f["memlock"]);
  const std::string clock = !own_boot.empty() && f["boot_id"] == own_boot
                                ? "this host's clock (the same boot)"
                                : "another clock (hop latencies are corrected by the estimated offset)";
  fmt::print("exo-launch: {}: real time: {}; clock source {}, NTP synchronized {}; {}\n", describe(host), rt,
             f["clocksource"], f["ntp_synchronized"], clock);
  std::fflush(stdout);
}

}  // namespace

std::vector<std::string> preflight_remote_hosts(const LaunchPlan& plan, std::string_view own_identity,
                                                bool show_commands) {
  std::vector<const ProcessSpec*> specs;
  for (const auto& spec : plan.processes) {
    specs.push_back(&spec);
  }
  if (plan.estop) {
    specs.push_back(&*plan.estop);
  }
  std::vector<std::string> errors;
  const auto error = [&](std::string_view key_path, int line, const std::string& reason) {
    errors.push_back(fmt::format("{}: {}: {}{}", plan.source_path, key_path, reason,
                                 line > 0 ? fmt::format(" (line {})", line) : ""));
  };
  for (const HostSpec& host : plan.hosts) {
    std::vector<const ProcessSpec*> here;
    std::copy_if(specs.begin(), specs.end(), std::back_inserter(here),
                 [&](const ProcessSpec* spec) { return spec->host == host.name; });
    if (here.empty()) {
      continue;
    }
    if (!std::filesystem::is_regular_file(host.identity_file)) {
      error(host.key_path + ".identity_file", host.line,
            fmt::format("'{}' is not a file (the private key ssh offers to {})", host.identity_file,
                        describe(host)));
      continue;
    }
    std::string why;
    const std::string ssh = ssh_executable(why);
    if (ssh.empty()) {
      error(host.key_path, host.line, why);
      continue;
    }
    std::vector<std::string> words{"sh", "-c", std::string(kPreflightScript), "exo-launch-preflight"};
    std::set<std::string> dirs;
    std::set<std::string> programs;
    for (const ProcessSpec* spec : here) {
      dirs.insert(remote_working_dir(host, *spec));
      programs.insert(remote_program(host, *spec));
    }
    words.insert(words.end(), dirs.begin(), dirs.end());
    words.emplace_back("--");
    words.insert(words.end(), programs.begin(), programs.end());
    const std::vector<std::string> argv = ssh_argv(host, shell_join(words));
    if (show_commands) {
      fmt::print("pre-flight of host {}:\n    {}\n", host.name, shell_join(argv));
      std::fflush(stdout);
    }
    const Captured run = run_captured(ssh, argv, kPreflightTimeout_s);
    if (run.timed_out) {
      error(host.key_path, host.line,
            fmt::format("the pre-flight on {} did not finish within {:g} s", describe(host), kPreflightTimeout_s));
      continue;
    }
    if (WIFEXITED(run.wait_status) && WEXITSTATUS(run.wait_status) == 255) {
      error(host.key_path, host.line, login_failure(host, run));
      continue;
    }
    if (run.out.find("\ndone") == std::string::npos && run.out.rfind("done", 0) != 0) {
      error(host.key_path, host.line,
            fmt::format("the pre-flight on {} failed (a POSIX sh login shell is needed): {}", describe(host),
                        last_line(run.err)));
      continue;
    }
    // Which processes use a directory or a program, to name them in the errors.
    const auto users_of = [&](auto&& uses) {
      std::vector<const ProcessSpec*> users;
      std::copy_if(here.begin(), here.end(), std::back_inserter(users), uses);
      return users;
    };
    std::istringstream lines(run.out);
    std::string line;
    while (std::getline(lines, line)) {
      const std::size_t space = line.find(' ');
      const std::string kind = line.substr(0, space);
      std::string rest = space == std::string::npos ? "" : line.substr(space + 1);
      if (kind == "nosetsid") {
        error(host.key_path, host.line,
              fmt::format("{} has no 'setsid' (util-linux), which runs each process in its own process group",
                          describe(host)));
      } else if (kind == "noenvdefault") {
        error(host.key_path, host.line,
              fmt::format("{}: its 'env' has no --default-signal/--ignore-signal (GNU coreutils >= 8.31), which "
                          "give each process back the SIGINT that a background job of sh ignores",
                          describe(host)));
      } else if (kind == "nodir") {
        for (const ProcessSpec* spec : users_of([&](const ProcessSpec* s) { return remote_working_dir(host, *s) == rest; })) {
          error(spec->working_dir.empty() ? host.key_path + ".working_dir" : spec->key_path + ".working_dir",
                spec->working_dir.empty() ? host.line : spec->working_dir_line_number,
                fmt::format("'{}' is not a directory on {}", rest, describe(host)));
        }
      } else if (kind == "missing" || kind == "notexec") {
        for (const ProcessSpec* spec : users_of([&](const ProcessSpec* s) { return remote_program(host, *s) == rest; })) {
          error(spec->key_path + ".command", spec->command_line_number,
                fmt::format("'{}' {} on {}", rest, kind == "missing" ? "does not exist" : "is not an executable file",
                            describe(host)));
        }
      } else if (kind == "host") {
        print_host_report(host, rest);
      } else if (kind == "version") {
        const std::size_t split = rest.find(' ');
        const std::string program = rest.substr(0, split);
        const std::string reported = split == std::string::npos ? "" : rest.substr(split + 1);
        if (reported == own_identity) {
          continue;
        }
        for (const ProcessSpec* spec : users_of([&](const ProcessSpec* s) { return remote_program(host, *s) == program; })) {
          error(spec->key_path + ".command", spec->command_line_number,
                fmt::format("'{}' on {} is another build: it reports '{}', this exo-launch is '{}' (install the "
                            "same build on every host)",
                            program, describe(host), reported, own_identity));
        }
      }
    }
  }
  return errors;
}

std::optional<std::string> domain_in_use(const LaunchPlan& plan, const std::filesystem::path& launcher_path,
                                         std::string& note) {
  std::string domain;   // the first exo program's, as for the device and the transport
  std::string device;
  std::vector<std::string> transport;
  bool exo_program = false;
  for (const auto& spec : plan.processes) {
    if (std::filesystem::path(spec.command).filename().string().rfind("exo-", 0) != 0) continue;
    exo_program = true;
    for (std::size_t i = 0; i + 1 < spec.args.size(); ++i) {
      const std::string& option = spec.args[i];
      const std::string& value = spec.args[i + 1];
      if (option == "--domain" && domain.empty()) domain = value;
      if (option == "--device" && device.empty()) device = value;
      if (option == "--transport" && transport.empty()) transport = {"--transport", value};
      if (option == "--discovery-server") {
        note = "not checked: the processes discover through a discovery server, not up before they start";
        return std::nullopt;
      }
    }
  }
  if (!exo_program) return std::nullopt;
  const std::filesystem::path doctor = launcher_path.parent_path() / "exo-doctor";
  if (::access(doctor.c_str(), X_OK) != 0) {
    note = fmt::format("not checked: no {}", doctor.string());
    return std::nullopt;
  }
  std::vector<std::string> argv{doctor.string(), "--domain-free", "--device", device.empty() ? "exo" : device,
                                "--listen-ms", "1000"};
  if (!domain.empty()) argv.insert(argv.end(), {"--domain", domain});
  argv.insert(argv.end(), transport.begin(), transport.end());
  // With security only a participant with an identity authenticates and sees the others.
  if (!plan.security.empty()) argv.insert(argv.end(), {"--security", plan.security});
  const Captured run = run_captured(doctor.string(), argv, 15.0);
  const std::string said = last_line(run.out.empty() ? run.err : run.out);
  if (run.timed_out || !WIFEXITED(run.wait_status) || WEXITSTATUS(run.wait_status) > 1) {
    return fmt::format("the domain could not be checked ({}): {}", shell_join(argv), said);
  }
  if (WEXITSTATUS(run.wait_status) == 1) return said;
  note = said;
  return std::nullopt;
}

}  // namespace exo::launch
