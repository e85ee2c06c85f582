# DDS Security (label security): the keystore, refusals at start, permissions and a rogue
# participant with real processes (security_test.sh); the secure real-time run; what a capture of
# the network sees (capture_test.sh, its analyzer rtps_capture.py and the analyzer's self-test,
# which builds captures in memory: no network, label unit too).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME security.rtps_capture_selftest
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/rtps_capture_selftest.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/rtps_capture.py)
set_tests_properties(security.rtps_capture_selftest PROPERTIES LABELS "unit;security" TIMEOUT 60)

if(NOT TARGET exo-plant)
  return()
endif()

# A rogue (no certificate) or permitted participant's attempts on a domain.
add_executable(security_probe security_probe.cpp)
target_link_libraries(security_probe PRIVATE exo::dds_transport exo::process_support CLI11::CLI11 fmt::fmt exo::warnings)

add_test(NAME integration.security.processes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 120)
set_tests_properties(integration.security.processes PROPERTIES
  LABELS "integration;security" TIMEOUT 180 SKIP_RETURN_CODE 77)

# The real-time run of the distributed tests, every process secure: the same bounds and tolerances.
add_test(NAME integration.security.realtime_nominal_1kHz
  COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/distributed/realtime_test.sh $<TARGET_FILE_DIR:exo-plant>
          ${PROJECT_SOURCE_DIR} 80 secure)
set_tests_properties(integration.security.realtime_nominal_1kHz PROPERTIES
  LABELS "integration;security" TIMEOUT 90 SKIP_RETURN_CODE 77
  RESOURCE_LOCK exo_distributed_cpu)  # it measures timing: never beside another timing test

# A 3 s real-time run across two network namespaces captured by tcpdump: plaintext without
# security, nothing readable with --security. Needs root, ip and tcpdump (scripts/setup.sh), else
# skipped (77). About 5 s a case.
add_test(NAME integration.security.capture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/capture_test.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 190)  # shares the multihost tests' range (RESOURCE_LOCK)
set_tests_properties(integration.security.capture PROPERTIES
  LABELS "integration;security" TIMEOUT 120
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK exo_distributed_cpu)  # real-time processes: never at once with the distributed tests
