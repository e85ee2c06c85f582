#include "doctor_checks.h"

#include <algorithm>
#include <charconv>
#include <sstream>

#include <fmt/format.h>

namespace exo::doctor {

namespace {

constexpr std::uint32_t kDiscoveryGroup = (239U << 24) | (255U << 16) | 1U;  // 239.255.0.1
constexpr unsigned kRouteUp = 0x1;
constexpr unsigned kInterfaceUp = 0x1;
constexpr unsigned kInterfaceLoopback = 0x8;
constexpr unsigned kInterfaceMulticast = 0x1000;

std::string ipv4_text(std::uint32_t a) {
  return fmt::format("{}.{}.{}.{}", a >> 24, (a >> 16) & 0xFF, (a >> 8) & 0xFF, a & 0xFF);
}

int prefix_length(std::uint32_t mask) {
  int n = 0;
  while (n < 32 && (mask & (0x80000000U >> n)) != 0) ++n;
  return n;
}

std::string join(const std::vector<std::string>& parts, std::string_view separator) {
  std::string text;
  for (const auto& p : parts) {
    if (!text.empty()) text += separator;
    text += p;
  }
  return text;
}

std::string describe(const dds::DiscoveredParticipant& p) {
  return fmt::format("'{}'{} (host id {:04x}, pid {}{}{})", p.name.empty() ? "?" : p.name,
                     p.device.empty() ? "" : " of device '" + p.device + "'", p.host_id, p.pid16,
                     p.ipv4_unicast.empty() ? "" : ", " + join(p.ipv4_unicast, " "),
                     p.build_identity.empty() ? "" : ", " + p.build_identity);
}

bool is_exo(const dds::DiscoveredParticipant& p) { return p.build_identity.rfind("exo ", 0) == 0; }

}  // namespace

const char* to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::ok: return "ok";
    case Verdict::warn: return "warn";
    case Verdict::fail: return "FAIL";
  }
  return "?";
}

Finding judge_realtime(bool fifo_allowed, std::optional<long> rt_runtime_us) {
  Finding f{"realtime", Verdict::ok, "", ""};
  const std::string budget = !rt_runtime_us ? "RT budget unknown"
                             : *rt_runtime_us < 0 ? "RT budget unlimited (sched_rt_runtime_us = -1)"
                                                  : fmt::format("RT budget {} µs a second", *rt_runtime_us);
  if (fifo_allowed) {
    f.detail = "SCHED_FIFO allowed (--fifo-priority works); " + budget;
    return f;
  }
  f.verdict = Verdict::warn;
  f.detail = "SCHED_FIFO refused: --fifo-priority falls back to normal scheduling (measured: ~10 % deadline "
             "misses at 1 kHz on 2 loaded vCPUs instead of ~1-3 %); " + budget;
  f.fix = "run the processes as root, or give their user an rtprio limit: echo '@exo - rtprio 90' | sudo tee "
          "/etc/security/limits.d/exo.conf, sudo groupadd -f exo, sudo usermod -aG exo $USER, log in again";
  return f;
}

Finding judge_memlock(std::optional<std::uint64_t> soft_limit_bytes, bool privileged) {
  Finding f{"memlock", Verdict::ok, "", ""};
  if (!soft_limit_bytes) {
    f.detail = "RLIMIT_MEMLOCK unlimited (--lock-memory works)";
  } else if (privileged) {
    f.detail = fmt::format("RLIMIT_MEMLOCK {} KiB, but this user may lock beyond it (root / CAP_IPC_LOCK)",
                           *soft_limit_bytes / 1024);
  } else {
    f.verdict = Verdict::warn;
    f.detail = fmt::format("RLIMIT_MEMLOCK {} KiB: --lock-memory (mlockall) will be refused, page faults "
                           "can then stall the loop", *soft_limit_bytes / 1024);
    f.fix = "echo '@exo - memlock unlimited' | sudo tee -a /etc/security/limits.d/exo.conf (user in group exo), "
            "log in again";
  }
  return f;
}

Finding judge_shm(const std::vector<std::string>& stale, std::size_t in_use) {
  Finding f{"shm", Verdict::ok, "", ""};
  if (stale.empty()) {
    f.detail = fmt::format("/dev/shm: no stale Fast DDS file ({} in use)", in_use);
    return f;
  }
  f.verdict = Verdict::warn;
  const std::size_t shown = std::min<std::size_t>(stale.size(), 5);
  f.detail = fmt::format("/dev/shm: {} Fast DDS file(s) no live process uses (a killed run's): {}{}", stale.size(),
                         join(std::vector<std::string>(stale.begin(), stale.begin() + static_cast<long>(shown)), " "),
                         stale.size() > shown ? " ..." : "");
  f.fix = "exo-launch --clean-shm (removes only files no live process uses)";
  return f;
}

std::vector<Route> parse_routes(std::string_view text) {
  std::vector<Route> routes;
  std::istringstream in{std::string(text)};
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string iface, destination, gateway, flags, refcnt, use, metric, mask;
    if (!(fields >> iface >> destination >> gateway >> flags >> refcnt >> use >> metric >> mask)) continue;
    auto hex = [](const std::string& s, std::uint32_t& out) {
      const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), out, 16);
      return error == std::errc{} && end == s.data() + s.size();
    };
    std::uint32_t raw_destination = 0, raw_mask = 0, raw_flags = 0;
    if (!hex(destination, raw_destination) || !hex(mask, raw_mask) || !hex(flags, raw_flags)) continue;
    // The kernel prints the network-order word as a native integer (little endian here).
    auto host_order = [](std::uint32_t v) {
      return ((v & 0xFF) << 24) | ((v & 0xFF00) << 8) | ((v >> 8) & 0xFF00) | (v >> 24);
    };
    routes.push_back(Route{iface, host_order(raw_destination), host_order(raw_mask), raw_flags});
  }
  return routes;
}

Finding judge_multicast(const std::vector<Route>& routes, const std::vector<Interface>& interfaces) {
  Finding f{"multicast", Verdict::ok, "", ""};
  const Route* best = nullptr;
  for (const auto& r : routes) {
    if ((r.flags & kRouteUp) == 0 || (kDiscoveryGroup & r.mask) != (r.destination & r.mask)) continue;
    if (best == nullptr || prefix_length(r.mask) > prefix_length(best->mask)) best = &r;
  }
  if (best == nullptr) {
    f.verdict = Verdict::warn;
    f.detail = "no route to 239.255.0.1 (Fast DDS discovery): processes on other hosts will not find each other; "
               "one host is unaffected (shared memory)";
    f.fix = "sudo ip route add 224.0.0.0/4 dev <interface to the other hosts>";
    return f;
  }
  const auto it = std::find_if(interfaces.begin(), interfaces.end(),
                               [&](const Interface& i) { return i.name == best->interface; });
  const unsigned flags = it == interfaces.end() ? 0 : it->flags;
  const std::string route = fmt::format("239.255.0.1 goes via {} (route {}/{})", best->interface,
                                        ipv4_text(best->destination), prefix_length(best->mask));
  if ((flags & kInterfaceLoopback) != 0 || (flags & kInterfaceUp) == 0 || (flags & kInterfaceMulticast) == 0) {
    f.verdict = Verdict::warn;
    f.detail = route + ", which is " +
               ((flags & kInterfaceLoopback) != 0 ? std::string("loopback")
                : (flags & kInterfaceUp) == 0    ? std::string("down")
                                                 : std::string("not multicast-capable")) +
               ": other hosts will not discover this one";
    f.fix = "sudo ip route add 224.0.0.0/4 dev <interface to the other hosts>; sudo ip link set <it> multicast on";
    return f;
  }
  f.detail = route + ", up and multicast-capable";
  return f;
}

Finding judge_clocksource(std::string_view current, std::string_view available) {
  Finding f{"clock", Verdict::ok, "", ""};
  static constexpr std::string_view fast[] = {"tsc", "kvm-clock", "arch_sys_counter", "hyperv_clocksource_tsc_page",
                                              "xen"};
  const bool is_fast = std::find(std::begin(fast), std::end(fast), current) != std::end(fast);
  if (current.empty()) {
    f.verdict = Verdict::warn;
    f.detail = "clock source unknown (/sys/devices/system/clocksource not readable)";
    return f;
  }
  if (is_fast) {
    f.detail = fmt::format("clock source {} (clock_gettime without a system call)", current);
    return f;
  }
  f.verdict = Verdict::warn;
  f.detail = fmt::format("clock source {}: every clock_gettime is a slow device read (several µs), several per "
                         "period in every process", current);
  if (available.find("tsc") != std::string_view::npos) {
    f.fix = "echo tsc | sudo tee /sys/devices/system/clocksource/clocksource0/current_clocksource";
  } else {
    f.fix = "no faster clock source is offered (available: " + std::string(available) + ")";
  }
  return f;
}

DomainPorts domain_ports(int domain) {
  const int base = 7400 + 250 * domain;
  return DomainPorts{base, base + 1, base + 10, base + 11, base + 249};
}

Finding judge_firewall(int domain, const std::optional<std::string>& nft_ruleset) {
  const DomainPorts p = domain_ports(domain);
  Finding f{"firewall", Verdict::ok, "", ""};
  const std::string ports = fmt::format("domain {} uses UDP {}-{} (multicast {} and {}, unicast from {})", domain,
                                        p.discovery_multicast, p.last, p.discovery_multicast, p.user_multicast,
                                        p.first_discovery_unicast);
  if (!nft_ruleset) {
    f.detail = ports + "; no nftables ruleset readable here (not checked)";
    return f;
  }
  // An input chain with "policy drop" drops the domain's packets unless a rule accepts them; a rule
  // naming the range or the multicast port is taken as that acceptance.
  bool drops = false;
  std::istringstream in(*nft_ruleset);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("hook input") != std::string::npos && line.find("policy drop") != std::string::npos) drops = true;
  }
  const bool accepts = nft_ruleset->find(std::to_string(p.discovery_multicast)) != std::string::npos;
  if (drops && !accepts) {
    f.verdict = Verdict::warn;
    f.detail = ports + "; an nftables input chain drops by default and no rule names the domain's ports: "
                       "other hosts' samples will not arrive";
    f.fix = fmt::format("sudo nft add rule inet filter input udp dport {}-{} accept", p.discovery_multicast, p.last);
    return f;
  }
  f.detail = ports + (drops ? "; the input chain drops by default but a rule names these ports"
                            : "; no input chain drops by default");
  return f;
}

std::vector<Finding> judge_domain(int domain, const dds::ParticipantScan& scan, std::string_view own_identity,
                                  const std::vector<std::string>& local_ipv4, std::string_view device) {
  std::vector<Finding> findings;
  std::vector<std::string> exo_peers, other_devices, others;
  for (const auto& p : scan.others) {
    // Another device's processes are in another partition: a run of `device` never meets them.
    const bool other_device = !device.empty() && !p.device.empty() && p.device != device;
    (!is_exo(p) ? others : other_device ? other_devices : exo_peers).push_back(describe(p));
  }
  Finding who{"domain", Verdict::ok, "", ""};
  if (scan.others.empty()) {
    who.detail = fmt::format("domain {}: no other participant (this host's id {:04x})", domain, scan.own_host_id);
  } else if (exo_peers.empty()) {
    who.detail = fmt::format("domain {}: no exo process{}{}", domain,
                             device.empty() ? "" : fmt::format(" of device '{}'", device),
                             other_devices.empty() ? "" : "; other devices' (no conflict): " + join(other_devices, "; "));
    if (!others.empty()) who.detail += "; other participants: " + join(others, "; ");
  } else {
    who.verdict = Verdict::warn;
    who.detail = fmt::format("domain {} is in use{}: {}{}{}", domain,
                             device.empty() ? "" : fmt::format(" by device '{}'", device), join(exo_peers, "; "),
                             other_devices.empty() ? "" : "; other devices' (no conflict): " + join(other_devices, "; "),
                             others.empty() ? "" : "; other participants: " + join(others, "; "));
    who.fix = "a new run here would meet these processes: pick a free domain (--domain, --set domain_id=) or "
              "another device name (--device, --set device=)";
  }
  findings.push_back(std::move(who));

  for (const auto& p : scan.others) {
    if (is_exo(p) && p.build_identity != own_identity) {
      findings.push_back(Finding{"version", Verdict::fail,
                                 fmt::format("{} runs '{}', this host has '{}': their samples would not agree",
                                             describe(p), p.build_identity, own_identity),
                                 "install the same exo build on every host (the .deb of one build)"});
    }
    const bool same_id = p.host_id == scan.own_host_id;
    const bool local = std::any_of(p.ipv4_unicast.begin(), p.ipv4_unicast.end(), [&](const std::string& a) {
      return std::find(local_ipv4.begin(), local_ipv4.end(), a) != local_ipv4.end();
    });
    if (same_id && !p.ipv4_unicast.empty() && !local) {
      findings.push_back(Finding{
          "host-id", Verdict::fail,
          fmt::format("{} has this host's Fast DDS host id {:04x} but none of its addresses is this host's: the two "
                      "will try shared memory with each other and lose samples",
                      describe(p), scan.own_host_id),
          "give each host (container) its own network identity, from which Fast DDS derives the host id"});
    }
  }
  return findings;
}

std::string format(const std::vector<Finding>& findings) {
  std::string text;
  for (const auto& f : findings) {
    text += fmt::format("[{:^4}] {}: {}\n", to_string(f.verdict), f.check, f.detail);
    if (!f.fix.empty()) text += fmt::format("       fix: {}\n", f.fix);
  }
  return text;
}

int exit_code(const std::vector<Finding>& findings) noexcept {
  return std::any_of(findings.begin(), findings.end(), [](const Finding& f) { return f.verdict == Verdict::fail; })
             ? 1
             : 0;
}

}  // namespace exo::doctor
