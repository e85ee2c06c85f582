# exo-security: makes, renews, checks and exports a deployment's DDS Security keystore.
add_executable(exo-security exo_security_main.cpp)
target_link_libraries(exo-security PRIVATE exo::dds_security CLI11::CLI11 fmt::fmt exo::warnings)
