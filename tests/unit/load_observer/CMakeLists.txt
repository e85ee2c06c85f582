# unit tests of components/load_observer
exo_unit_test(adaptive_super_twisting_observer_test SOURCES adaptive_super_twisting_observer_test.cpp
  DEPS exo::load_observer)
exo_unit_test(cascade_observer_test SOURCES cascade_observer_test.cpp DEPS exo::load_observer)
