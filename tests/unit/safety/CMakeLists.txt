# unit tests of components/safety
exo_unit_test(safety_test SOURCES command_watchdog_test.cpp DEPS exo::safety)
