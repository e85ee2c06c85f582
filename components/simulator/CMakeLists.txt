exo_component(simulator SOURCES simulator.cpp PUBLIC_DEPS exo::scenario nlohmann_json::nlohmann_json
  PRIVATE_DEPS exo::closed_loop exo::run_output)

add_executable(exo-sim exo_sim_main.cpp)
target_link_libraries(exo-sim PRIVATE exo::simulator exo::run_output exo::scenario CLI11::CLI11 fmt::fmt exo::warnings)
