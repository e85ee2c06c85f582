# exo-estop: engage or reset the plant's e-stop latch over exo/estop, and wait for the plant's
# status to acknowledge it.
add_executable(exo-estop exo_estop_main.cpp)
target_link_libraries(exo-estop PRIVATE exo::estop_request exo::dds_transport exo::dds_node exo::process_support exo::scenario CLI11::CLI11 fmt::fmt exo::warnings)
