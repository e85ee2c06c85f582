# Benchmarks print figures; they are not correctness tests. Run: build/release/tests/benchmarks/exo-core-benchmark
find_package(benchmark REQUIRED)

add_executable(exo-core-benchmark core_benchmark.cpp)
target_link_libraries(exo-core-benchmark PRIVATE exo::closed_loop exo::scenario benchmark::benchmark exo::warnings)
target_compile_definitions(exo-core-benchmark PRIVATE EXO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A smoke run under CTest (label bench) so the benchmark binary cannot rot; the figures come from a full run.
add_test(NAME benchmark.core.smoke COMMAND exo-core-benchmark --benchmark_min_time=0.01 --benchmark_filter=Step)
set_tests_properties(benchmark.core.smoke PROPERTIES LABELS bench)

# The live server's publish() as exo-monitor's intake sees it (paced, clients subscribed) and its
# intake ring alone. Run: build/release/bin/exo-live-server-benchmark
find_package(Boost 1.74 REQUIRED)
add_executable(exo-live-server-benchmark live_server_benchmark.cpp)
target_link_libraries(exo-live-server-benchmark PRIVATE exo::live_server Boost::headers benchmark::benchmark exo::warnings)
add_test(NAME benchmark.live_server.smoke COMMAND exo-live-server-benchmark --benchmark_min_time=0.01
         --benchmark_filter=SampleIntakePushPop/64)
set_tests_properties(benchmark.live_server.smoke PROPERTIES LABELS bench)

if(EXO_BUILD_DDS)
  include(dds_floor.cmake)
endif()

# MCAP write throughput (none/zstd/lz4) against CSV lines with fmt. Run: build/release/bin/exo-mcap-benchmark
add_executable(exo-mcap-benchmark mcap_benchmark.cpp)
target_link_libraries(exo-mcap-benchmark PRIVATE exo::mcap fmt::fmt benchmark::benchmark exo::warnings)
add_test(NAME benchmark.mcap.smoke COMMAND exo-mcap-benchmark --benchmark_min_time=0.01)
set_tests_properties(benchmark.mcap.smoke PROPERTIES LABELS bench)

# exo-monitor's writers on a real run's samples: series.csv against run.mcap (none/zstd/lz4).
# Run: build/release/bin/exo-recording-benchmark runs/<run>/run.mcap (scripts/live_benchmark.sh makes one).
if(TARGET exo_monitor_core)
  add_executable(exo-recording-benchmark recording_benchmark.cpp)
  target_link_libraries(exo-recording-benchmark PRIVATE exo::monitor_core exo::scenario exo::mcap fmt::fmt
    nlohmann_json::nlohmann_json exo::warnings)
endif()
