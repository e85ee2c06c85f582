# Live tests: exo's recorder and servers against the real third-party readers and clients they are
# for (label live). They need node and the npm packages of each folder, installed by
# scripts/setup.sh, and skip (exit 77) without them.
add_test(NAME live.mcap_reference_reader
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_reference_reader.sh $<TARGET_FILE:exo-mcap-sample-writer>
          ${CMAKE_CURRENT_BINARY_DIR}/mcap)
set_tests_properties(live.mcap_reference_reader PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 300)

add_subdirectory(foxglove)
add_subdirectory(dashboard)

if(TARGET exo-plant)
  # Real runs' run.mcap against the reference readers (@mcap/core, @foxglove/omgidl-serialization).
  add_test(NAME live.mcap_recorded_runs
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_recorded_runs.sh $<TARGET_FILE_DIR:exo-plant> ${PROJECT_SOURCE_DIR} 100)
  set_tests_properties(live.mcap_recorded_runs PROPERTIES LABELS live SKIP_RETURN_CODE 77 TIMEOUT 150
    RESOURCE_LOCK exo_distributed_cpu)
endif()
