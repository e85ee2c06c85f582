#pragma once
/// exo-doctor's judgements: each check turns facts about this host (read by exo_doctor_main.cpp)
/// into a Finding with what was seen and, where something is wrong, the command that fixes it.
/// Pure functions of their inputs, so every verdict is unit-tested without the host's state.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "dds_transport/participant_scan.h"

namespace exo::doctor {

enum class Verdict { ok, warn, fail };

struct Finding {
  std::string check;   ///< "realtime", "memlock", "shm", "multicast", "clock", "firewall", "domain", ...
  Verdict verdict = Verdict::ok;
  std::string detail;  ///< what was seen
  std::string fix;     ///< what to run or change; empty when nothing is wrong
};

[[nodiscard]] const char* to_string(Verdict verdict) noexcept;

/// SCHED_FIFO: whether a thread of this user could take it; the kernel's RT budget
/// (/proc/sys/kernel/sched_rt_runtime_us, -1 = unlimited) when readable.
Finding judge_realtime(bool fifo_allowed, std::optional<long> rt_runtime_us);

/// mlockall (--lock-memory): the soft RLIMIT_MEMLOCK (nullopt = unlimited) and whether the
/// process may lock regardless (root / CAP_IPC_LOCK).
Finding judge_memlock(std::optional<std::uint64_t> soft_limit_bytes, bool privileged);

/// Fast DDS files of this user in /dev/shm that no live process uses (components/shm_cleanup's
/// rule: not open, not mapped, no live lock): what a killed run leaves.
Finding judge_shm(const std::vector<std::string>& stale, std::size_t in_use);

struct Route {
  std::string interface;
  std::uint32_t destination = 0;  ///< IPv4, host byte order
  std::uint32_t mask = 0;
  unsigned flags = 0;             ///< RTF_* (1 = up)
};
/// /proc/net/route's table (header line first).
[[nodiscard]] std::vector<Route> parse_routes(std::string_view proc_net_route);

struct Interface {
  std::string name;
  unsigned flags = 0;  ///< IFF_* from /sys/class/net/<name>/flags
};
/// Fast DDS discovers peers on other hosts by multicast to 239.255.0.1: a route must cover it on
/// an interface that is up and multicast-capable (loopback does not count).
Finding judge_multicast(const std::vector<Route>& routes, const std::vector<Interface>& interfaces);

/// The clock source behind CLOCK_MONOTONIC: with tsc (or a paravirtual clock) clock_gettime is a
/// vDSO read; with hpet/acpi_pm every read is a slow device access, at 1 kHz in every process.
Finding judge_clocksource(std::string_view current, std::string_view available);

/// RTPS's well-known UDP ports of a domain (PB 7400, DG 250, PG 2, d0 0, d1 10, d2 1, d3 11).
struct DomainPorts {
  int discovery_multicast;     ///< 7400 + 250·d
  int user_multicast;          ///< 7401 + 250·d
  int first_discovery_unicast; ///< 7410 + 250·d (+ 2 per participant of the host)
  int first_user_unicast;      ///< 7411 + 250·d (+ 2 per participant of the host)
  int last;                    ///< 7400 + 250·d + 249: the domain's whole range
};
[[nodiscard]] DomainPorts domain_ports(int domain);

/// An nftables ruleset (nullopt: not readable here) against the domain's ports: an input chain
/// whose policy is drop blocks them unless a rule accepts them.
Finding judge_firewall(int domain, const std::optional<std::string>& nft_ruleset);

/// Who else is on the domain: another run (exo participants; with `device` not empty, only those
/// of that device or announcing none, the others listed as no conflict), a build whose identity differs
/// (version or IDL: its samples would not agree with ours), and a participant with this host's
/// Fast DDS host id whose addresses are not this host's (two hosts with one id try shared memory
/// with each other, and their samples are lost).
std::vector<Finding> judge_domain(int domain, const dds::ParticipantScan& scan, std::string_view own_identity,
                                  const std::vector<std::string>& local_ipv4, std::string_view device = {});

/// One line per finding ("[ ok ] check: detail"), its fix indented below.
[[nodiscard]] std::string format(const std::vector<Finding>& findings);

/// 0 when nothing failed (warnings allowed), 1 otherwise.
[[nodiscard]] int exit_code(const std::vector<Finding>& findings) noexcept;

}  // namespace exo::doctor
