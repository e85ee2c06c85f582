# The reference Foxglove client (@foxglove/ws-protocol, pinned in package-lock.json) against the
# live server: exo-live-server-fixture publishes two channels, client.mjs checks them.
add_executable(exo-live-server-fixture live_server_fixture.cpp)
target_link_libraries(exo-live-server-fixture PRIVATE exo::live_server exo::warnings)
add_test(NAME live.foxglove_reference_client
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_client.sh $<TARGET_FILE:exo-live-server-fixture>)
set_tests_properties(live.foxglove_reference_client PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 120)
