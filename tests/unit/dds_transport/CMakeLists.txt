# unit/integration tests of components/dds_transport (one process, a private domain)
exo_unit_test(dds_transport_test
  SOURCES participant_test.cpp endpoint_test.cpp shm_cleanup_test.cpp sample_source_test.cpp
          abandoned_shared_memory_test.cpp device_scope_test.cpp transport_qos_test.cpp
          wire_capture_test.cpp
  DEPS exo::dds_transport)
