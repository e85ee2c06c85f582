# unit tests of components/plant_simulation
