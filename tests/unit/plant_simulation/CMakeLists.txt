# unit tests of components/plant_simulation
exo_unit_test(plant_simulation_test
  SOURCES plant_simulation_test.cpp gaussian_noise_test.cpp
  DEPS exo::plant_simulation)
