// exo-doctor: checks what this host needs for an exo run and prints the fix for what is wrong:
// real-time rights (SCHED_FIFO, memlock), Fast DDS leftovers in /dev/shm, the multicast route of
// discovery, the clock source, the firewall and the domain's ports, and who is on the domain
// (another run, a build of another version or IDL, a host-id collision). The judgements are
// doctor_checks.h; this file reads the host.
#include <ifaddrs.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "dds_node/node.h"
#include "dds_transport/participant.h"
#include "dds_transport/participant_scan.h"
#include "doctor_checks.h"
#include "scenario/scenario.h"
#include "shm_cleanup/shm_cleanup.h"

namespace {

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string first_line(const std::optional<std::string>& text) {
  if (!text) return "";
  return text->substr(0, text->find('\n'));
}

bool fifo_allowed() {
  bool allowed = false;
  std::thread probe([&] {
    sched_param param{};
    param.sched_priority = 1;
    allowed = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  });
  probe.join();
  return allowed;
}

std::vector<exo::doctor::Interface> interfaces() {
  std::vector<exo::doctor::Interface> found;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/sys/class/net", error)) {
    const std::string flags = first_line(read_file(entry.path().string() + "/flags"));
    found.push_back({entry.path().filename().string(), flags.empty() ? 0U : static_cast<unsigned>(std::stoul(flags, nullptr, 16))});
  }
  return found;
}

std::vector<std::string> local_ipv4() {
  std::vector<std::string> addresses;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return addresses;
  for (ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
    addresses.emplace_back(text);
  }
  freeifaddrs(list);
  return addresses;
}

std::optional<std::string> nft_ruleset() {
  if (!std::filesystem::exists("/usr/sbin/nft")) return std::nullopt;
  FILE* pipe = popen("/usr/sbin/nft list ruleset 2>/dev/null", "r");
  if (pipe == nullptr) return std::nullopt;
  std::string text;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  return pclose(pipe) == 0 ? std::optional<std::string>(text) : std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-doctor: checks this host for an exo run and prints the fix for what is wrong.\n"
               "Exit code 0: nothing failed (warnings allowed); 1: a check failed; 2: bad option."};
  std::optional<int> domain;
  std::string qos_file;
  int listen_ms = 2000;
  bool no_scan = false;
  std::string device;
  exo::dds::TransportKind transport = exo::dds::TransportKind::automatic;
  std::optional<exo::dds::DiscoveryServer> discovery_server;
  app.add_option("--domain", domain, "the DDS domain to check (default $EXO_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  app.add_option("--qos", qos_file, "QoS profiles file (default $EXO_QOS_FILE, the installed or the source copy)");
  app.add_option("--listen-ms", listen_ms, "how long to listen for participants on the domain")
      ->check(CLI::Range(100, 60000))
      ->capture_default_str();
  app.add_flag("--no-scan", no_scan, "do not join the domain (local checks only)");
  bool domain_free = false;
  app.add_flag("--domain-free", domain_free,
               "only this: is the domain free of exo processes of --device? One line; exit 0 free, 1 in use "
               "(exo-launch's pre-flight)");
  app.add_option("--device", device, "the device of the run to check for: other devices' processes are no conflict");
  exo::add_transport_options(app, transport, discovery_server);
  std::optional<std::string> security_dir;
  exo::add_security_option(app, security_dir);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // "2: bad option", whatever CLI11's own code for it
  }
  if (app.count("--device") > 0) {
    if (const auto problem = exo::device_name_problem(device)) {
      std::cerr << "exo-doctor: error: --device: " << *problem << "\n";
      return 2;
    }
  }

  using namespace exo::doctor;
  // Who is on domain d, seen by a participant with this command line's QoS, transport and identity.
  const auto scan_domain = [&](int d) {
    exo::dds::ParticipantOptions options = exo::dds::ParticipantOptions::named("exo-doctor", d);
    options.qos_file = qos_file;
    options.transport = transport;
    options.discovery_server = discovery_server;
    options.security_dir = security_dir;
    options.security_role = "doctor";
    return exo::dds::scan_participants(options, std::chrono::milliseconds(listen_ms));
  };
  if (domain_free) {
    try {
      const int d = exo::dds::resolve_domain_id(domain);
      const auto scan = scan_domain(d);
      const Finding who = judge_domain(d, scan, exo::dds::build_identity(), local_ipv4(), device).front();
      std::cout << "exo-doctor: " << who.detail << (who.fix.empty() ? "" : " (" + who.fix + ")") << "\n" << std::flush;
      return who.verdict == Verdict::ok ? 0 : 1;
    } catch (const std::exception& e) {
      std::cerr << "exo-doctor: error: could not join the domain: " << e.what() << "\n";
      return 2;
    }
  }
  std::vector<Finding> findings;
  const auto rt_runtime = first_line(read_file("/proc/sys/kernel/sched_rt_runtime_us"));
  findings.push_back(judge_realtime(fifo_allowed(), rt_runtime.empty() ? std::nullopt : std::optional<long>(std::stol(rt_runtime))));
  rlimit memlock{};
  getrlimit(RLIMIT_MEMLOCK, &memlock);
  findings.push_back(judge_memlock(memlock.rlim_cur == RLIM_INFINITY ? std::nullopt
                                                                     : std::optional<std::uint64_t>(memlock.rlim_cur),
                                   geteuid() == 0));
  exo::shm::CleanupOptions shm_options;
  shm_options.dry_run = true;
  const exo::shm::CleanupResult shm = exo::shm::remove_stale_fastdds_files(shm_options);
  findings.push_back(judge_shm(shm.removed, shm.in_use.size()));
  findings.push_back(judge_multicast(parse_routes(read_file("/proc/net/route").value_or("")), interfaces()));
  findings.push_back(judge_clocksource(first_line(read_file("/sys/devices/system/clocksource/clocksource0/current_clocksource")),
                                       first_line(read_file("/sys/devices/system/clocksource/clocksource0/available_clocksource"))));
  try {
    const int d = exo::dds::resolve_domain_id(domain);
    findings.push_back(judge_firewall(d, nft_ruleset()));
    if (!no_scan) {
      const auto scan = scan_domain(d);
      for (auto& f : judge_domain(d, scan, exo::dds::build_identity(), local_ipv4(), device)) findings.push_back(std::move(f));
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "exo-doctor: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    findings.push_back(Finding{"domain", Verdict::fail, std::string("could not join the domain: ") + e.what(),
                               "check the QoS profiles file (--qos) and the domain id"});
  }
  std::cout << "exo-doctor: " << exo::dds::build_identity() << "\n" << format(findings) << std::flush;
  return exit_code(findings);
}
