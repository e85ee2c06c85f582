exo_unit_test(closed_loop_test SOURCES closed_loop_test.cpp DEPS exo::closed_loop exo::scenario)
