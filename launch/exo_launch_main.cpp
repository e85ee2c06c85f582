// exo-launch: starts the processes a launch file names and supervises them (docs/launch.md).
// Exit codes: 0 every process ended well; 1 a process failed; 2 bad input; 128+N interrupted by N.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "launch/console.h"
#include "launch/host.h"
#include "launch/launch_file.h"
#include "launch/remote_host.h"
#include "shm_cleanup/shm_cleanup.h"
#include "launch/supervisor.h"

namespace {

constexpr int kExitBadInput = 2;

std::string executable_dir() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string(".") : self.parent_path().string();
}

#ifndef EXO_BUILD_IDENTITY
#error "EXO_BUILD_IDENTITY must be defined by the build (launch/CMakeLists.txt)"
#endif
constexpr const char* kBuildIdentity = EXO_BUILD_IDENTITY;

/// Every problem that would stop a process from starting, as "<file>: <key>: <reason> (line N)":
/// local executables and directories, then each remote host's pre-flight (remote_host.h).
std::vector<std::string> check_plan(const exo::launch::LaunchPlan& plan, bool show_commands) {
  std::vector<std::string> errors;
  for (const auto& spec : plan.processes) {
    const auto host = exo::launch::make_host(plan, spec.host);
    for (const auto& problem : host->check(spec)) {
      const int line = problem.key == "working_dir" ? spec.working_dir_line_number : spec.command_line_number;
      errors.push_back(fmt::format("{}: {}.{}: {}{}", plan.source_path, spec.key_path, problem.key, problem.reason,
                                   line > 0 ? fmt::format(" (line {})", line) : ""));
    }
  }
  for (auto& error : exo::launch::preflight_remote_hosts(plan, kBuildIdentity, show_commands)) {
    errors.push_back(std::move(error));
  }
  // Another run of the device on the domain would meet this one's processes (they refuse at
  // their start, one by one): said once, before anything starts.
  if (errors.empty()) {
    std::string note;
    if (const auto in_use = exo::launch::domain_in_use(plan, std::filesystem::read_symlink("/proc/self/exe"), note)) {
      errors.push_back(fmt::format("{}: {}", plan.source_path, *in_use));
    } else if (!note.empty() && show_commands) {
      fmt::print("domain: {}\n", note);
    }
  }
  return errors;
}

void print_plan(const exo::launch::LaunchPlan& plan) {
  fmt::print("launch '{}' from {}\n", plan.name, plan.source_path);
  fmt::print("variables:\n");
  for (const auto& variable : plan.variables) {
    fmt::print("  {} = {}  ({})\n", variable.name, variable.value, variable.origin);
  }
  fmt::print("processes (the run ends when every {}process has exited):\n",
             plan.has_terminal_process() ? "terminal " : "");
  for (const auto& spec : plan.processes) {
    const auto host = exo::launch::make_host(plan, spec.host);
    fmt::print("  {}: host {}, {}, {}, starts at +{:g} s\n", spec.name, host->name(), to_string(spec.role),
               spec.required ? "required" : "optional", spec.start_delay_s);
    fmt::print("    {}\n", host->command_line(spec));
  }
  fmt::print("shutdown: SIGINT, {:g} s, SIGTERM, {:g} s, SIGKILL; remove stale Fast DDS files: {}\n",
             plan.shutdown.grace_period_s, plan.shutdown.terminate_timeout_s, plan.shutdown.clean_shm ? "yes" : "no");
}

int clean_shm_only() {
  const auto result = exo::shm::remove_stale_fastdds_files({});
  for (const auto& name : result.removed) {
    fmt::print("removed /dev/shm/{}\n", name);
  }
  fmt::print("{} stale Fast DDS file(s) removed, {} in use left alone\n", result.removed.size(), result.in_use.size());
  for (const auto& failure : result.failed) {
    fmt::print(stderr, "exo-launch: cannot remove /dev/shm/{}\n", failure);
  }
  return result.failed.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Starts the processes a launch file names (on this host or, through ssh, on the hosts it declares), prefixes their output with their\n"
      "names, waits until the run ends, forwards Ctrl-C, stops everything and leaves no orphans and\n"
      "no stale Fast DDS shared-memory files. Schema and rules: docs/launch.md.",
      "exo-launch"};
  std::string launch_file;
  std::vector<std::string> assignments;
  bool dry_run = false;
  bool clean_shm = false;
  std::string color = "auto";
  app.set_version_flag("--version", kBuildIdentity);
  app.add_option("launch_file", launch_file, "The launch file (YAML), e.g. launch/local.yaml");
  app.add_option("--set", assignments, "Overrides a variable of the launch file (repeatable): --set domain_id=7")
      ->type_name("KEY=VALUE");
  app.add_flag("--dry-run", dry_run, "Prints the resolved variables and command lines, checks them, starts nothing");
  app.add_option("--color", color, "Colour the name prefixes: auto (on a TTY), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  app.add_flag("--clean-shm", clean_shm,
               "Only removes every unused Fast DDS file of this user from /dev/shm (after a killed run)");
  app.footer(
      "The run ends when every process with role 'terminal' has exited (or, with none, every process),\n"
      "when a required process fails, or on SIGINT/SIGTERM. The rest then get SIGINT, SIGTERM after\n"
      "shutdown.grace_period_s, SIGKILL after shutdown.terminate_timeout_s.\n"
      "Exit status: 0 every process exited 0 or was stopped by the launcher's SIGINT/SIGTERM;\n"
      "1 a process failed (non-zero exit, crash, needed SIGKILL, could not start);\n"
      "2 bad command line or launch file; 128+N the launcher was interrupted by signal N.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return app.exit(version);
  } catch (const CLI::ParseError& error) {
    app.exit(error);
    return kExitBadInput;
  }

  if (clean_shm) {
    return clean_shm_only();
  }
  if (launch_file.empty()) {
    fmt::print(stderr, "exo-launch: a launch file is required (see --help)\n");
    return kExitBadInput;
  }

  exo::launch::LoadOptions options;
  options.build_dir = executable_dir();
  for (const auto& assignment : assignments) {
    const std::size_t equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      fmt::print(stderr, "exo-launch: --set {}: expected KEY=VALUE\n", assignment);
      return kExitBadInput;
    }
    options.overrides.emplace_back(assignment.substr(0, equals), assignment.substr(equals + 1));
  }

  try {
    const exo::launch::LaunchPlan plan = exo::launch::load_launch_file(launch_file, options);
    if (dry_run) {
      print_plan(plan);
    }
    const std::vector<std::string> errors = check_plan(plan, dry_run);
    for (const auto& error : errors) {
      fmt::print(stderr, "exo-launch: {}\n", error);
    }
    if (!errors.empty()) {
      return kExitBadInput;
    }
    if (dry_run) {
      return 0;
    }
    std::fflush(stdout);
    std::size_t name_width = 0;
    for (const auto& spec : plan.processes) {
      name_width = std::max(name_width, spec.name.size());
    }
    exo::launch::Console console(name_width, exo::launch::Console::color_wanted(color));
    exo::launch::Supervisor supervisor(plan, console);
    return supervisor.run();
  } catch (const exo::launch::LaunchFileError& error) {
    fmt::print(stderr, "exo-launch: {}\n", error.what());
    return kExitBadInput;
  } catch (const std::exception& error) {
    fmt::print(stderr, "exo-launch: error: {}\n", error.what());
    return 1;
  }
}
