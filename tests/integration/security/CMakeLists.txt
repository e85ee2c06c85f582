# DDS Security with real processes: the keystore, refusals at start, permissions, a rogue
# participant (tests/integration/security/security_test.sh).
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
