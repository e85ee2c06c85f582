# unit tests of components/ekf
exo_unit_test(extended_kalman_filter_test SOURCES extended_kalman_filter_test.cpp DEPS exo::ekf exo::load_observer)
# The open-loop leg helper is shared with the load_observer tests.
target_include_directories(extended_kalman_filter_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../load_observer)
