# exo-launch across three network namespaces with a real sshd in two of them (label multihost):
# needs root, ip and /usr/sbin/sshd (scripts/setup.sh installs openssh-server), else skipped (77).
if(NOT TARGET exo-plant OR NOT TARGET exo-launch)
  return()
endif()
add_test(NAME integration.multihost.three_hosts
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 190)  # domains 211-230: a range of its own
set_tests_properties(integration.multihost.three_hosts PROPERTIES
  LABELS "integration;multihost" TIMEOUT 240
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK exo_distributed_cpu)  # real-time processes: never at once with the distributed tests

# Network faults between two namespaces (netfault_test.sh: 2 ms delay + 5 % loss, the link down
# 5 s and 30 s, reconnection without a restart): needs root, ip and iptables, else skipped (77);
# its delay-and-loss case needs exo-packet-delayer (tests/support, libnetfilter_queue). Four runs
# of 8, 20, 20 and 46 s: about 2.5 min.
add_test(NAME integration.multihost.network_faults
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netfault_test.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 190)  # shares three_hosts' range (RESOURCE_LOCK)
set_tests_properties(integration.multihost.network_faults PROPERTIES
  LABELS "integration;multihost" TIMEOUT 300
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK exo_distributed_cpu)
