# What the network sees of exo's DDS traffic (label security). The analyzer, rtps_capture.py, reads
# tcpdump's pcap files; its self-test builds captures in memory (no network, label unit too).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME security.rtps_capture_selftest
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/rtps_capture_selftest.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/rtps_capture.py)
set_tests_properties(security.rtps_capture_selftest PROPERTIES LABELS "unit;security" TIMEOUT 60)

# A 3 s real-time run across two network namespaces captured by tcpdump: plaintext without
# security, nothing readable with --security (that case only where exo-security is built). Needs
# root, ip and tcpdump (scripts/setup.sh), else skipped (77). About 5 s a case.
if(NOT TARGET exo-plant)
  return()
endif()
add_test(NAME integration.security.capture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/capture_test.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 190)  # shares the multihost tests' range (RESOURCE_LOCK)
set_tests_properties(integration.security.capture PROPERTIES
  LABELS "integration;security" TIMEOUT 120
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK exo_distributed_cpu)  # real-time processes: never at once with the distributed tests
