#pragma once
/// A process on a remote host (docs/launch.md, "Remote hosts"), started through the system's
/// OpenSSH client:
///
///   ssh -o BatchMode=yes -o StrictHostKeyChecking=yes ... -T -p PORT -l USER ADDRESS -- 'sh -c WRAPPER ...'
///
/// ssh forwards no signals without a pty, so the remote side is a small POSIX-sh wrapper (kRemoteWrapper):
/// it starts the process with setsid (its own session and process group, stdin /dev/null, SIGINT
/// and SIGQUIT back to their defaults with env --default-signal), prints
/// its pid, and reads its own stdin, which is ssh's: a line INT, TERM or KILL is sent to the
/// process group; end of file (the launcher closed the pipe, or ssh died and sshd closed the
/// session) sends SIGTERM and, kRemoteKillAfter_s later, SIGKILL. The wrapper exits with the
/// process's status (128+N after signal N), which ssh returns as its own.
///
/// The pre-flight (preflight_remote_hosts) logs in once per host before anything starts: the
/// working directories exist, every command is an executable file, setsid and env --default-signal
/// are there, and every exo
/// program (a command named exo-*) prints the launcher's own build identity for --version.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "launch/host.h"
#include "launch/launch_file.h"

namespace exo::launch {

/// Seconds between the wrapper's SIGTERM and its SIGKILL once ssh is gone.
inline constexpr int kRemoteKillAfter_s = 2;

std::unique_ptr<Host> make_remote_host(const HostSpec& host);

/// The ssh command line that runs `remote_command` (one string for the remote login shell) on `host`.
std::vector<std::string> ssh_argv(const HostSpec& host, const std::string& remote_command);

/// Every problem of the remote hosts the plan's processes (and e-stop) use, as
/// "<file>: <key path>: <reason>"; empty if each is ready. `own_identity` is the launcher's
/// "exo <version> idl <hash>". With `show_commands`, prints each host's pre-flight command.
std::vector<std::string> preflight_remote_hosts(const LaunchPlan& plan, std::string_view own_identity,
                                                bool show_commands);

/// The pre-flight's look at the domain: the refusal if exo processes of the plan's device (the
/// exo programs' --device, default exo) are already on its domain (their --domain, else
/// $EXO_DOMAIN_ID, else 0), from `exo-doctor --domain-free` beside `launcher_path`. nullopt if
/// free, or if it cannot be asked (no exo program in the plan, no exo-doctor there, or a
/// discovery server, which is not up yet); `note` then says why it was not asked.
std::optional<std::string> domain_in_use(const LaunchPlan& plan, const std::filesystem::path& launcher_path,
                                         std::string& note);

}  // namespace exo::launch
