# exo-doctor: checks a host for an exo run (doctor_checks: the judgements, unit-tested; the main
# reads the host and joins the domain to see who is there).
add_library(exo_doctor_checks STATIC doctor_checks.cpp)
add_library(exo::doctor_checks ALIAS exo_doctor_checks)
target_include_directories(exo_doctor_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(exo_doctor_checks PUBLIC exo::dds_transport PRIVATE fmt::fmt exo::warnings)
add_executable(exo-doctor exo_doctor_main.cpp)
target_link_libraries(exo-doctor PRIVATE exo::doctor_checks exo::dds_transport exo::scenario exo::dds_node exo::shm_cleanup CLI11::CLI11 exo::warnings)
