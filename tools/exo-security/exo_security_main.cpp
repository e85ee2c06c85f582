// exo-security: a deployment's DDS Security keystore (docs/security.md).
//   exo-security create DIR [--days N] [--ca-days N] [--device NAME] [--domains MIN-MAX]
//   exo-security check DIR [--warn-days N]        what expires when; exit 1 if anything is invalid
//   exo-security renew DIR ROLE [--days N | --not-before T --not-after T]
//   exo-security export DIR --roles R[,R...] --to OUT   what a host needs for its roles, no CA key
// Exit codes: 0 done, 1 check found a problem, 2 bad option or keystore.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "dds_security/keystore.h"
#include "dds_security/roles.h"

namespace {

namespace fs = std::filesystem;
namespace sec = exo::security;

sec::Clock::time_point parse_time_option(const std::string& text, const char* option) {
  const auto time = sec::parse_time(text);
  if (!time) throw std::invalid_argument(std::string{option} + ": '" + text + "' is not YYYY-MM-DD[THH:MM:SS] (UTC)");
  return *time;
}

int check(const fs::path& keystore, int warn_days) {
  std::error_code error;
  if (!fs::is_directory(keystore, error)) {
    throw sec::SecurityError(keystore.string() + ": no such keystore folder (make one with exo-security create)");
  }
  const auto now = sec::Clock::now();
  int problems = 0;
  for (const sec::CheckedFile& line : sec::check_keystore(keystore, now)) {
    std::string verdict = "ok";
    std::string when = line.not_after ? "until " + sec::format_time(*line.not_after) : "";
    if (!line.problem.empty()) {
      verdict = "FAIL";
      ++problems;
    } else if (line.not_after) {
      const auto days_left = std::chrono::duration_cast<std::chrono::hours>(*line.not_after - now).count() / 24;
      when += fmt::format(" ({} days left)", days_left);
      if (days_left < warn_days) verdict = "WARN";
    }
    std::cout << fmt::format("{:<5} {:<27} {:<31} {}{}\n", verdict, line.file, line.subject, when,
                             line.problem.empty() ? "" : "  " + line.problem);
  }
  std::cout << (problems == 0 ? "exo-security: keystore usable\n"
                              : fmt::format("exo-security: {} problem(s)\n", problems));
  return problems == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-security: the DDS Security keystore of an exo deployment (docs/security.md)"};
  app.require_subcommand(1);
  std::string keystore;

  sec::KeystoreOptions create_options;
  std::string domains = "0-232";
  auto* create = app.add_subcommand("create", "make a new keystore: two CAs, the governance, every role's identity");
  create->add_option("dir", keystore, "keystore folder (must not exist, or be empty)")->required();
  create->add_option("--days", create_options.days, "each role's certificate and permissions lifetime")
      ->check(CLI::PositiveNumber)->capture_default_str();
  create->add_option("--ca-days", create_options.ca_days, "the CAs' lifetime")->check(CLI::PositiveNumber)
      ->capture_default_str();
  create->add_option("--device", create_options.device,
                     "the device(s) granted: partition exo.<device>, a pattern (* = every device)")
      ->capture_default_str();
  create->add_option("--domains", domains, "the DDS domains governed and granted, MIN-MAX")->capture_default_str();

  int warn_days = 30;
  auto* check_command = app.add_subcommand("check", "what expires when; exit 1 if anything is expired or invalid");
  check_command->add_option("dir", keystore, "keystore folder")->required();
  check_command->add_option("--warn-days", warn_days, "WARN what expires within this many days")
      ->capture_default_str();

  std::string role;
  sec::RenewOptions renew_options;
  std::string not_before, not_after;
  auto* renew = app.add_subcommand("renew", "a role's new key and certificate, its permissions re-signed");
  renew->add_option("dir", keystore, "keystore folder")->required();
  renew->add_option("role", role, std::string{"one of "} + sec::role_names)->required();
  renew->add_option("--days", renew_options.days, "lifetime from now")->check(CLI::PositiveNumber)
      ->capture_default_str();
  renew->add_option("--not-before", not_before, "start instead, YYYY-MM-DD[THH:MM:SS] UTC");
  renew->add_option("--not-after", not_after, "end instead, YYYY-MM-DD[THH:MM:SS] UTC");

  std::vector<std::string> export_list;
  std::string out;
  auto* export_command = app.add_subcommand("export", "copy what a host needs for its roles (no CA key) to a folder");
  export_command->add_option("dir", keystore, "keystore folder")->required();
  export_command->add_option("--roles", export_list, "roles the host runs")->required()->delimiter(',');
  export_command->add_option("--to", out, "folder to make (must not exist, or be empty)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*create) {
      const auto dash = domains.find('-');
      try {
        create_options.domain_min = std::stoi(domains.substr(0, dash));
        create_options.domain_max = dash == std::string::npos ? create_options.domain_min : std::stoi(domains.substr(dash + 1));
      } catch (const std::exception&) {
        throw std::invalid_argument("--domains: '" + domains + "' is not MIN-MAX");
      }
      sec::create_keystore(keystore, create_options);
      std::cout << fmt::format("exo-security: keystore {} made: roles {}; certificates for {} days, CAs for {} days\n",
                               keystore, sec::role_names, create_options.days, create_options.ca_days);
      return 0;
    }
    if (*check_command) return check(keystore, warn_days);
    if (*renew) {
      if (!not_before.empty()) renew_options.not_before = parse_time_option(not_before, "--not-before");
      if (!not_after.empty()) renew_options.not_after = parse_time_option(not_after, "--not-after");
      sec::renew_role(keystore, role, renew_options);
      std::cout << fmt::format("exo-security: {} renewed in {}: a new key and certificate; give the host its new "
                               "{}/ folder and restart the process\n", role, keystore, role);
      return 0;
    }
    sec::export_roles(keystore, export_list, out);
    std::cout << fmt::format("exo-security: {} exported to {} (no CA key)\n", fmt::join(export_list, ", "), out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "exo-security: error: " << e.what() << "\n";
    return 2;
  }
}
