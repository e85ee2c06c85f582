# unit tests of components/shm_cleanup (a scratch directory, no Fast DDS)
exo_unit_test(shm_cleanup_test SOURCES shm_cleanup_test.cpp DEPS exo::shm_cleanup)
