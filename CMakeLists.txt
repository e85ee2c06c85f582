cmake_minimum_required(VERSION 3.22)
project(exo VERSION 0.1.0 DESCRIPTION "Distributed real-time control of a two-joint exoskeleton" LANGUAGES CXX)

option(EXO_BUILD_TESTS "Build the unit and integration tests" ON)
option(EXO_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(EXO_BUILD_DDS "Build the Fast DDS processes (plant, observer, controller, monitor, launcher)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable lands in <build>/bin, so launch files find the processes next to exo-launch.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Warnings as an interface target every exo target links; no global flags.
add_library(exo_warnings INTERFACE)
add_library(exo::warnings ALIAS exo_warnings)
target_compile_options(exo_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
target_compile_features(exo_warnings INTERFACE cxx_std_20)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_subdirectory(components)
add_subdirectory(simulator)

if(EXO_BUILD_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  add_subdirectory(idl)
  add_subdirectory(plant)
  add_subdirectory(observer)
  add_subdirectory(controller)
  add_subdirectory(monitor)
endif()
add_subdirectory(launch)  # the launcher itself has no DDS dependency
add_subdirectory(tools)

# Installed layout (cmake --install, and the Debian package below): the programs in bin/, what
# they read at run time in share/exo/ (the QoS profiles, found there beside bin/ by
# components/dds_transport; the scenarios; the launch files, whose ${launch_dir}/../scenarios and
# ${build_dir} then point at share/exo/scenarios and bin/), the documentation in share/doc/exo/.
include(GNUInstallDirs)
set(exo_programs exo-sim exo-launch)
if(EXO_BUILD_DDS)
  list(APPEND exo_programs exo-plant exo-observer exo-controller exo-monitor exo-estop exo-doctor exo-security)
endif()
install(TARGETS ${exo_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES idl/qos_profiles.xml idl/exo.idl DESTINATION ${CMAKE_INSTALL_DATADIR}/exo)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/exo/scenarios FILES_MATCHING PATTERN "*.yaml")
install(FILES launch/local.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/exo/launch)
install(FILES monitor/layouts/exo-foxglove-layout.json DESTINATION ${CMAKE_INSTALL_DATADIR}/exo/layouts)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md" PATTERN "*.png")

# `cpack -G DEB` in the build folder: exo_<version>_amd64.deb, its dependencies read from the
# programs' shared libraries (dpkg-shlibdeps), so `apt-get install ./exo_*.deb` sets up a host.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME exo)
set(CPACK_PACKAGE_VENDOR "exo")
set(CPACK_PACKAGE_CONTACT "exo developers <exo@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# fastdds discovery, for a launch file's discovery_server (docs/launch.md).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS fastdds-tools)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "${PROJECT_DESCRIPTION}
The plant, observer (super-twisting differentiator and adaptive super-twisting
observer), controller (sliding-mode) and monitor processes over Fast DDS, the
in-process simulator exo-sim, the launcher exo-launch and the e-stop tool.")
include(CPack)

if(EXO_BUILD_TESTS OR EXO_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
