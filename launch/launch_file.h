#pragma once
/// The launch file (schema: docs/launch.md): which processes to start, where, with what, and how to
/// stop them. load_launch_file() parses, validates and substitutes ${...}. Like the scenario loader,
/// every error names the file, the key path and the reason: "<file>: <key.path>: <reason> (line N)".

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace exo::launch {

class LaunchFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ProcessRole {
  worker,    ///< runs until it exits or the run ends
  terminal,  ///< the run ends when every terminal process has exited (e.g. the monitor)
  service,   ///< started first, stopped once every other process has exited (the discovery server)
};

/// One process, every ${...} already substituted.
struct ProcessSpec {
  std::string name;
  std::string host = "local";  ///< "local" or the name of an entry of `hosts`
  std::string command;
  std::vector<std::string> args;
  std::vector<std::pair<std::string, std::string>> env;  ///< added to the launcher's environment
  std::string working_dir;                                ///< "" = the launcher's working directory
  double start_delay_s = 0.0;                             ///< after the run starts
  bool required = true;                                   ///< its failure stops the run
  ProcessRole role = ProcessRole::worker;
  std::string key_path;  ///< "processes[2]", to name it in later errors
  int line = 0;          ///< 1-based line of its entry, 0 if unknown
  int command_line_number = 0;      ///< 1-based line of `command`
  int working_dir_line_number = 0;  ///< 1-based line of `working_dir`, 0 if not given
  int host_line_number = 0;         ///< 1-based line of `host`, 0 if not given
  std::string transport;            ///< its `transport:` ("" = the file's default), already in `args`
};

/// A remote host (key `hosts`, docs/launch.md "Remote hosts"): where and as whom ssh logs in, and
/// what a process started there gets. Every ${...} already substituted.
struct HostSpec {
  std::string name;              ///< what `processes[i].host` names
  std::string address;           ///< ssh's destination: a host name or an IP address
  std::string user;              ///< the remote user
  int port = 22;
  std::string identity_file;     ///< the private key (ssh -i); the only one offered
  std::string known_hosts_file;  ///< "" = ssh's default (~/.ssh/known_hosts)
  std::string host_key_checking = "yes";  ///< StrictHostKeyChecking: "yes" or "accept-new"
  std::string working_dir;       ///< absolute, on the host: every process's default working directory
  std::string bin_dir;           ///< absolute, on the host: where a command without '/' is found
  std::vector<std::pair<std::string, std::string>> env;  ///< given to every process on the host
  /// Absolute, on the host: the keystore its exo programs get as --security (an `exo-security
  /// export` of its roles); "" = the file's `security:`.
  std::string security;
  std::string key_path;          ///< "hosts[1]", to name it in later errors
  int line = 0;
};

/// The stop sequence: SIGINT, grace_period_s, SIGTERM, terminate_timeout_s, SIGKILL.
struct ShutdownPolicy {
  double grace_period_s = 5.0;
  double terminate_timeout_s = 5.0;
  bool clean_shm = true;  ///< remove stale Fast DDS files from /dev/shm after the run
};

struct ResolvedVariable {
  std::string name;
  std::string value;
  std::string origin;  ///< "built-in", "variables", "--set"
};

struct LaunchPlan {
  std::string name;
  std::string source_path;
  std::vector<ResolvedVariable> variables;  ///< built-ins first, then the file's, in order
  std::vector<HostSpec> hosts;  ///< the remote hosts, in file order ("local" is implicit)
  std::vector<ProcessSpec> processes;
  ShutdownPolicy shutdown;
  /// The operator's e-stop command (key `estop`, e.g. exo-estop --domain ${domain_id}): while the
  /// run goes, a line "e"/"estop" or "r"/"reset" on the launcher's stdin runs it with `engage` or
  /// `reset` and `--reason TEXT` appended, as an optional process (docs/launch.md).
  std::optional<ProcessSpec> estop;
  /// `transport:` (auto | shm | udp), given as --transport to every exo program that makes a
  /// participant unless its process sets its own; "" = none given (the programs' default, auto).
  std::string transport;
  /// `discovery_server:`: the address processes get as --discovery-server ADDRESS:PORT; the server
  /// itself is the service process at the front of `processes` (fastdds discovery -i 0 ...).
  std::optional<std::string> discovery_server;
  /// `security:` (absolute, or "" for none): the keystore every exo program on this host (and on
  /// a host without its own `security:`) gets as --security; "" = no DDS Security (docs/security.md).
  std::string security;
  /// `live:` ADDRESS:PORT (or "" for none): exo-monitor gets --live there, its live view
  /// (Foxglove WebSocket and the dashboard, docs/live_channels.md).
  std::string live;

  [[nodiscard]] bool has_terminal_process() const noexcept;
  /// The remote host `name`, or nullptr for "local" (the reader refuses any other name).
  [[nodiscard]] const HostSpec* find_host(std::string_view name) const noexcept;
};

struct LoadOptions {
  std::vector<std::pair<std::string, std::string>> overrides;  ///< --set KEY=VALUE, in order
  std::string build_dir;  ///< the default of ${build_dir} (the exo-launch executable's folder)
};

/// Reads and validates `path`. Throws LaunchFileError.
LaunchPlan load_launch_file(const std::string& path, const LoadOptions& options);
/// Parses YAML text; `origin` names it in errors and `launch_dir` is ${launch_dir}.
LaunchPlan parse_launch_file(const std::string& yaml_text, const std::string& origin,
                             const std::string& launch_dir, const LoadOptions& options);

const char* to_string(ProcessRole role) noexcept;

}  // namespace exo::launch
