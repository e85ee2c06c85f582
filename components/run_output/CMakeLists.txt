exo_component(run_output SOURCES run_output.cpp PUBLIC_DEPS exo::closed_loop PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)
