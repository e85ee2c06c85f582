# Test tools that are programs (the headers here are included by the tests directly).

# exo-packet-delayer: delays and drops the packets of an NFQUEUE for the network fault tests
# (tests/integration/multihost/netfault_test.sh). Its schedule is pure and tested everywhere; the
# program needs libnetfilter_queue (Debian libnetfilter-queue-dev, scripts/setup.sh).
exo_unit_test(packet_schedule_test SOURCES packet_delayer/packet_schedule_test.cpp)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(NETFILTER_QUEUE QUIET IMPORTED_TARGET libnetfilter_queue)
endif()
if(NOT NETFILTER_QUEUE_FOUND)
  message(STATUS "libnetfilter_queue not found (libnetfilter-queue-dev, scripts/setup.sh): exo-packet-delayer "
                 "is not built, and the network fault test skips its delay-and-loss case")
  return()
endif()
add_executable(exo-packet-delayer packet_delayer/exo_packet_delayer_main.cpp)
target_link_libraries(exo-packet-delayer PRIVATE PkgConfig::NETFILTER_QUEUE CLI11::CLI11 exo::warnings)
target_compile_features(exo-packet-delayer PRIVATE cxx_std_20)
