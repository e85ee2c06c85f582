# unit tests of components/mcap: writer -> reader round trips, CRCs, bad input, the byte layout
exo_unit_test(mcap_test SOURCES crc32_test.cpp mcap_round_trip_test.cpp mcap_bad_input_test.cpp
  mcap_layout_test.cpp DEPS exo::mcap)

# Test tool: writes the file the reference reader (tests/live/mcap) validates, and its expectation.
add_executable(exo-mcap-sample-writer mcap_sample_writer.cpp)
target_link_libraries(exo-mcap-sample-writer PRIVATE exo::mcap nlohmann_json::nlohmann_json exo::warnings)

# The same library built as if libzstd-dev and liblz4-dev were missing, to test that case here.
add_library(exo_mcap_without_compression STATIC
  ${PROJECT_SOURCE_DIR}/components/mcap/crc32.cpp ${PROJECT_SOURCE_DIR}/components/mcap/byte_sink.cpp
  ${PROJECT_SOURCE_DIR}/components/mcap/compression.cpp ${PROJECT_SOURCE_DIR}/components/mcap/mcap_writer.cpp
  ${PROJECT_SOURCE_DIR}/components/mcap/mcap_reader.cpp)
target_include_directories(exo_mcap_without_compression PUBLIC ${PROJECT_SOURCE_DIR}/components)
target_link_libraries(exo_mcap_without_compression PRIVATE exo::warnings)
exo_unit_test(mcap_without_compression_test SOURCES mcap_without_compression_test.cpp DEPS exo_mcap_without_compression)
