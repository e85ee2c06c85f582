add_test(NAME integration.exo_sim.cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exo_sim_cli_test.sh $<TARGET_FILE:exo-sim> ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.exo_sim.cli PROPERTIES LABELS integration TIMEOUT 120)
