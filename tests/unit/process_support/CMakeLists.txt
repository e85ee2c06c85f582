# process_support: the lock-free hand-offs of the processes and the IDL <-> math conversions.
exo_unit_test(process_support_test
  SOURCES spsc_ring_test.cpp latest_value_test.cpp wire_test.cpp input_sequence_test.cpp realtime_sample_log_test.cpp allocation_test.cpp
    seq_history_test.cpp clock_offset_test.cpp peer_reconnect_test.cpp
  DEPS exo::process_support exo::realtime)
