# The monitor's core (no Fast DDS: the IDL's sample classes and the transport interface only) and
# exo-monitor, its thin DDS main: subscribes to everything, logs the run folder exo-sim writes,
# plus latency figures.
add_library(exo_monitor_core monitor_core.cpp monitor_run.cpp sample_log_reader.cpp missing_commands.cpp
  safe_state_log.cpp run_recorder.cpp monitor_replay.cpp live_view.cpp run_outputs.cpp)
add_library(exo::monitor_core ALIAS exo_monitor_core)
target_include_directories(exo_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_monitor_core PUBLIC exo::process_support exo::run_output exo::closed_loop exo::metrics
  exo::mcap exo::live_channels exo::live_server nlohmann_json::nlohmann_json PRIVATE exo::idl_text exo::scenario exo::realtime fmt::fmt exo::warnings)

add_executable(exo-monitor exo_monitor_main.cpp monitor_estop.cpp monitor_intake.cpp live_options.cpp monitor_options.cpp)
target_link_libraries(exo-monitor PRIVATE exo::monitor_core exo::dds_node exo::estop_request exo::run_output
  CLI11::CLI11 fmt::fmt exo::warnings)
add_subdirectory(dashboard)  # the page exo-monitor --live serves
