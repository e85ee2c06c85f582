# The reference Foxglove client (@foxglove/ws-protocol, pinned in package-lock.json) against the
# live server: exo-live-server-fixture publishes two channels, client.mjs checks them.
add_executable(exo-live-server-fixture live_server_fixture.cpp)
target_link_libraries(exo-live-server-fixture PRIVATE exo::live_server exo::warnings)
add_test(NAME live.foxglove_reference_client
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_client.sh $<TARGET_FILE:exo-live-server-fixture>)
set_tests_properties(live.foxglove_reference_client PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 120)

# The live channels exo-monitor publishes (components/live_channels), every one decoded by the
# reference client with its advertised schema: exo-live-channels-fixture feeds LivePublisher a
# known pattern, channels_client.mjs checks every channel in both encodings.
if(TARGET exo::live_channels)
  add_executable(exo-live-channels-fixture live_channels_fixture.cpp)
  target_link_libraries(exo-live-channels-fixture PRIVATE exo::live_channels exo::warnings)
  add_test(NAME live.foxglove_channels_reference_client
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_client.sh $<TARGET_FILE:exo-live-channels-fixture> channels_client.mjs)
  set_tests_properties(live.foxglove_channels_reference_client PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

if(TARGET exo-plant)
  # A real real-time run with exo-monitor --live: the reference client's messages equal series.csv.
  add_test(NAME live.foxglove_live_run
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_live_run.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 120)
  set_tests_properties(live.foxglove_live_run PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 120
    RESOURCE_LOCK exo_distributed_cpu)
endif()

if(TARGET exo-plant)
  # exo-monitor --replay run.mcap --serve at 1x and at max speed, against the reference client.
  add_test(NAME live.foxglove_replay_serve
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_replay_serve.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 120)
  set_tests_properties(live.foxglove_replay_serve PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 120
    RESOURCE_LOCK exo_distributed_cpu)
endif()
