exo_component(plant_simulation SOURCES plant_simulation.cpp gaussian_noise.cpp PUBLIC_DEPS exo::model)
