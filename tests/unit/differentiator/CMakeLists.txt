# unit tests of components/differentiator
exo_unit_test(differentiator_test SOURCES super_twisting_differentiator_test.cpp DEPS exo::differentiator)
