# The monitor's core and its sample-log sequencer (no DDS: the IDL types and the in-memory transport).
exo_unit_test(monitor_test SOURCES sample_log_reader_test.cpp monitor_core_test.cpp tracking_estop_trigger_test.cpp
  missing_commands_test.cpp recording_test.cpp
  DEPS exo::monitor_core exo::idl_text exo::scenario)
