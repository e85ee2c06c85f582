# exo-launch: starts and supervises the processes a launch file names (docs/launch.md).
# It needs no Fast DDS (it only removes Fast DDS's shared-memory files by name), so it can be built
# with EXO_BUILD_DDS=OFF: add_subdirectory(launch) may live outside the DDS block.
add_library(exo_launch_core STATIC
  console.cpp
  host.cpp
  launch_file.cpp
  outcome.cpp
  remote_host.cpp
  supervisor.cpp
  variables.cpp)
add_library(exo::launch_core ALIAS exo_launch_core)
# Headers are included as "launch/<file>.h".
target_include_directories(exo_launch_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(exo_launch_core PUBLIC fmt::fmt PRIVATE exo::shm_cleanup exo::safety exo::live_server yaml-cpp exo::warnings)
target_compile_features(exo_launch_core PUBLIC cxx_std_20)

add_executable(exo-launch exo_launch_main.cpp)
target_link_libraries(exo-launch PRIVATE exo::launch_core exo::shm_cleanup CLI11::CLI11 fmt::fmt exo::warnings)
# The pre-flight refuses a remote exo program of another build: exo-launch knows its own identity,
# computed as components/dds_transport computes the one every participant announces (the version
# and the IDL's hash; the multi-host test fails if the two ever differ).
file(SHA256 ${PROJECT_SOURCE_DIR}/idl/exo.idl exo_launch_idl_sha256)
string(SUBSTRING ${exo_launch_idl_sha256} 0 12 exo_launch_idl_hash)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/exo.idl)
target_compile_definitions(exo-launch PRIVATE EXO_BUILD_IDENTITY="exo ${PROJECT_VERSION} idl ${exo_launch_idl_hash}")
# ${build_dir} defaults to the folder of exo-launch; launch/local.yaml expects exo-plant & co there.
if(NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  set_target_properties(exo-launch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
