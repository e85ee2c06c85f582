# The dashboard (monitor/dashboard, staged into <build>/share/exo/dashboard) in headless Debian
# chromium driven by playwright-core (pinned in package-lock.json): exo-dashboard-fixture serves
# it and publishes the live channels' JSON forms with a known pattern, dashboard_test.mjs checks
# what the page shows. run_dashboard_check.sh is the same check against a real exo-monitor --live.
add_executable(exo-dashboard-fixture dashboard_fixture.cpp)
target_link_libraries(exo-dashboard-fixture PRIVATE exo::live_server nlohmann_json::nlohmann_json exo::warnings)
if(TARGET exo_dashboard)  # monitor/dashboard, built with the DDS programs
  add_dependencies(exo-dashboard-fixture exo_dashboard)
endif()
add_test(NAME live.dashboard_fixture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fixture_test.sh $<TARGET_FILE:exo-dashboard-fixture>
                 ${CMAKE_BINARY_DIR}/share/exo/dashboard ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(live.dashboard_fixture PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 180)

if(TARGET exo-plant)
  # The same page on a real real-time run served by exo-monitor --live; screenshot dashboard_run.png.
  add_test(NAME live.dashboard_run
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_dashboard_run.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR}
                   140 ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(live.dashboard_run PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 180
    RESOURCE_LOCK exo_distributed_cpu)
endif()
