#include "doctor_checks.h"

#include <gtest/gtest.h>

namespace exo::doctor {
namespace {

// What this kernel prints: a default route via eth0 and the bridge's /24 (little-endian words).
constexpr char kRoutes[] =
    "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\t\tMTU\tWindow\tIRTT\n"
    "eth0\t00000000\t0101A8C0\t0003\t0\t0\t0\t00000000\t0\t0\t0\n"
    "br0\t0000E70A\t00000000\t0001\t0\t0\t0\t00FFFFFF\t0\t0\t0\n";

TEST(DoctorRoutes, ParsesTheKernelTableIntoHostOrder) {
  const auto routes = parse_routes(kRoutes);
  ASSERT_EQ(routes.size(), 2u);
  EXPECT_EQ(routes[0].interface, "eth0");
  EXPECT_EQ(routes[0].destination, 0u);
  EXPECT_EQ(routes[0].mask, 0u);
  EXPECT_EQ(routes[1].destination, (10u << 24) | (231u << 16));  // 10.231.0.0
  EXPECT_EQ(routes[1].mask, 0xFFFFFF00u);
  EXPECT_EQ(routes[1].flags, 1u);
}

TEST(DoctorMulticast, TheDefaultRouteOnAMulticastInterfaceIsEnough) {
  const auto f = judge_multicast(parse_routes(kRoutes), {{"eth0", 0x1003}, {"br0", 0x1003}});
  EXPECT_EQ(f.verdict, Verdict::ok) << f.detail;
  EXPECT_NE(f.detail.find("eth0"), std::string::npos);
}

TEST(DoctorMulticast, AMoreSpecificMulticastRouteWins) {
  std::string table = kRoutes;
  table += "br0\t000000E0\t00000000\t0001\t0\t0\t0\t000000F0\t0\t0\t0\n";  // 224.0.0.0/4 via br0
  const auto f = judge_multicast(parse_routes(table), {{"eth0", 0x1003}, {"br0", 0x1003}});
  EXPECT_EQ(f.verdict, Verdict::ok);
  EXPECT_NE(f.detail.find("via br0 (route 224.0.0.0/4)"), std::string::npos) << f.detail;
}

TEST(DoctorMulticast, NoRouteOrALoopbackOrDownInterfaceIsAWarningWithItsFix) {
  const std::string only_bridge =
      "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\t\tMTU\tWindow\tIRTT\n"
      "br0\t0000E70A\t00000000\t0001\t0\t0\t0\t00FFFFFF\t0\t0\t0\n";
  auto f = judge_multicast(parse_routes(only_bridge), {{"br0", 0x1003}});
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.fix.find("ip route add 224.0.0.0/4"), std::string::npos);
  f = judge_multicast(parse_routes(kRoutes), {{"eth0", 0x0008 | 0x1 | 0x1000}});  // loopback
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.detail.find("loopback"), std::string::npos);
  f = judge_multicast(parse_routes(kRoutes), {{"eth0", 0x1000}});  // not up
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.detail.find("down"), std::string::npos);
}

TEST(DoctorRealtime, RefusedFifoIsAWarningWithTheLimitsFix) {
  EXPECT_EQ(judge_realtime(true, 950000).verdict, Verdict::ok);
  const auto f = judge_realtime(false, 950000);
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.fix.find("rtprio"), std::string::npos);
  EXPECT_NE(judge_realtime(true, -1).detail.find("unlimited"), std::string::npos);
}

TEST(DoctorMemlock, ALowLimitWarnsUnlessTheUserMayLockAnyway) {
  EXPECT_EQ(judge_memlock(std::nullopt, false).verdict, Verdict::ok);
  EXPECT_EQ(judge_memlock(8u << 20, true).verdict, Verdict::ok);
  const auto f = judge_memlock(8u << 20, false);
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.detail.find("8192 KiB"), std::string::npos);
  EXPECT_NE(f.fix.find("memlock unlimited"), std::string::npos);
}

TEST(DoctorShm, StaleFilesAreNamedWithTheCleanCommand) {
  EXPECT_EQ(judge_shm({}, 12).verdict, Verdict::ok);
  const auto f = judge_shm({"fastrtps_port7412", "fast_datasharing_01.0f"}, 3);
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.detail.find("fastrtps_port7412"), std::string::npos);
  EXPECT_NE(f.fix.find("exo-launch --clean-shm"), std::string::npos);
}

TEST(DoctorClock, TscIsFastHpetIsAWarningWithTheSwitchWhenTscIsOffered) {
  EXPECT_EQ(judge_clocksource("tsc", "tsc hpet acpi_pm").verdict, Verdict::ok);
  EXPECT_EQ(judge_clocksource("kvm-clock", "kvm-clock tsc").verdict, Verdict::ok);
  auto f = judge_clocksource("hpet", "tsc hpet acpi_pm");
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.fix.find("echo tsc"), std::string::npos);
  f = judge_clocksource("acpi_pm", "hpet acpi_pm");
  EXPECT_EQ(f.fix.find("echo tsc"), std::string::npos);
  EXPECT_EQ(judge_clocksource("", "").verdict, Verdict::warn);
}

TEST(DoctorFirewall, PortsFollowTheRtpsFormulaAndADroppingInputChainWarns) {
  const DomainPorts p = domain_ports(7);
  EXPECT_EQ(p.discovery_multicast, 7400 + 250 * 7);
  EXPECT_EQ(p.user_multicast, 7401 + 250 * 7);
  EXPECT_EQ(p.first_discovery_unicast, 7410 + 250 * 7);
  EXPECT_EQ(p.first_user_unicast, 7411 + 250 * 7);
  EXPECT_EQ(p.last, 7649 + 250 * 7);
  EXPECT_EQ(judge_firewall(7, std::nullopt).verdict, Verdict::ok);
  const std::string dropping = "table inet filter {\n chain input {\n  type filter hook input priority 0; policy drop;\n }\n}\n";
  const auto f = judge_firewall(7, dropping);
  EXPECT_EQ(f.verdict, Verdict::warn);
  EXPECT_NE(f.fix.find("udp dport 9150-9399 accept"), std::string::npos) << f.fix;
  const std::string accepting = dropping.substr(0, dropping.size() - 4) + "  udp dport 9150-9399 accept\n }\n}\n";
  EXPECT_EQ(judge_firewall(7, accepting).verdict, Verdict::ok);
  EXPECT_EQ(judge_firewall(7, "table inet filter {\n chain input {\n  type filter hook input priority 0; policy accept;\n }\n}\n").verdict,
            Verdict::ok);
}

dds::DiscoveredParticipant participant(std::string name, std::uint16_t host, std::vector<std::string> ips,
                                       std::string identity) {
  dds::DiscoveredParticipant p;
  p.name = std::move(name);
  p.host_id = host;
  p.pid16 = 42;
  p.ipv4_unicast = std::move(ips);
  p.build_identity = std::move(identity);
  return p;
}

TEST(DoctorDomain, AnEmptyDomainIsOkAndARunningExoProcessIsNamed) {
  dds::ParticipantScan scan;
  scan.own_host_id = 0x78fd;
  auto f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"10.0.0.1"});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].verdict, Verdict::ok);
  scan.others.push_back(participant("plant", 0x78fd, {"10.0.0.1"}, "exo 0.1.0 idl abc"));
  scan.others.push_back(participant("ros2", 0x1234, {"10.0.0.9"}, ""));
  f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"10.0.0.1"});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].verdict, Verdict::warn);
  EXPECT_NE(f[0].detail.find("'plant'"), std::string::npos);
  EXPECT_NE(f[0].detail.find("other participants: 'ros2'"), std::string::npos) << f[0].detail;
  EXPECT_EQ(exit_code(f), 0);
}

TEST(DoctorDomain, AnotherBuildOnTheDomainFailsNamingBothIdentities) {
  dds::ParticipantScan scan;
  scan.own_host_id = 0x78fd;
  scan.others.push_back(participant("controller", 0x1111, {"10.0.0.2"}, "exo 0.0.9 idl def"));
  const auto f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"10.0.0.1"});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].check, "version");
  EXPECT_EQ(f[1].verdict, Verdict::fail);
  EXPECT_NE(f[1].detail.find("exo 0.0.9 idl def"), std::string::npos);
  EXPECT_NE(f[1].detail.find("exo 0.1.0 idl abc"), std::string::npos);
  EXPECT_EQ(exit_code(f), 1);
}

TEST(DoctorDomain, ThisHostsIdOnAnotherHostsAddressesIsACollision) {
  dds::ParticipantScan scan;
  scan.own_host_id = 0x78fd;
  scan.others.push_back(participant("plant", 0x78fd, {"10.0.0.1"}, "exo 0.1.0 idl abc"));     // this host
  scan.others.push_back(participant("observer", 0x78fd, {"10.0.0.7"}, "exo 0.1.0 idl abc"));  // another one
  const auto f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"127.0.0.1", "10.0.0.1"});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].check, "host-id");
  EXPECT_NE(f[1].detail.find("'observer'"), std::string::npos);
  EXPECT_NE(f[1].detail.find("78fd"), std::string::npos);
}

TEST(DoctorDomain, AnotherDevicesProcessesAreNoConflictForADeviceGiven) {
  dds::ParticipantScan scan;
  scan.own_host_id = 0x78fd;
  auto left = participant("plant", 0x78fd, {"10.0.0.1"}, "exo 0.1.0 idl abc");
  left.device = "left";
  scan.others.push_back(left);
  auto f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"10.0.0.1"}, "right");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].verdict, Verdict::ok) << f[0].detail;
  EXPECT_NE(f[0].detail.find("no exo process of device 'right'"), std::string::npos) << f[0].detail;
  EXPECT_NE(f[0].detail.find("'plant' of device 'left'"), std::string::npos) << f[0].detail;
  // The same device, or no device given: the run would meet it.
  for (const std::string_view device : {std::string_view("left"), std::string_view()}) {
    f = judge_domain(3, scan, "exo 0.1.0 idl abc", {"10.0.0.1"}, device);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].verdict, Verdict::warn) << device;
    EXPECT_NE(f[0].detail.find("'plant' of device 'left'"), std::string::npos) << f[0].detail;
  }
}

TEST(DoctorFormat, EveryFindingIsALineAndItsFixIsIndentedBelow) {
  const std::string text = format({Finding{"clock", Verdict::ok, "tsc", ""}, Finding{"shm", Verdict::warn, "2 stale", "clean"}});
  EXPECT_EQ(text, "[ ok ] clock: tsc\n[warn] shm: 2 stale\n       fix: clean\n");
}

}  // namespace
}  // namespace exo::doctor
