# The monitor's sample-log sequencer (no DDS in it; it only needs the IDL types).
exo_unit_test(monitor_test
  SOURCES sample_log_reader_test.cpp ${PROJECT_SOURCE_DIR}/monitor/sample_log_reader.cpp
  DEPS exo::idl)
target_include_directories(monitor_test PRIVATE ${PROJECT_SOURCE_DIR}/monitor)
