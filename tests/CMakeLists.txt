# Tests: unit (pure libraries only), integration (real processes), bench (benchmarks, not run by ctest
# by default). Labels let `ctest -L unit` pick a layer.
if(EXO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)

  # exo_unit_test(<name> SOURCES ... DEPS ...): one gtest binary, its cases discovered into CTest.
  function(exo_unit_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main exo::warnings)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
    target_compile_definitions(${name} PRIVATE
      EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      EXO_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/reference")
    gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endfunction()

  add_subdirectory(unit)
  add_subdirectory(support)  # test tools: exo-packet-delayer
  add_subdirectory(live)     # label live: the recorder and servers against npm reference clients
endif()

if(EXO_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(EXO_BUILD_TESTS)
  add_subdirectory(integration)
endif()
