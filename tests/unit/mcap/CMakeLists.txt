# unit tests of components/mcap: writer -> reader round trips, CRCs, bad input, the byte layout
exo_unit_test(mcap_test SOURCES crc32_test.cpp mcap_round_trip_test.cpp mcap_bad_input_test.cpp
  mcap_layout_test.cpp DEPS exo::mcap)

# Test tool: writes the file the reference reader (tests/live/mcap) validates, and its expectation.
add_executable(exo-mcap-sample-writer mcap_sample_writer.cpp)
target_link_libraries(exo-mcap-sample-writer PRIVATE exo::mcap nlohmann_json::nlohmann_json exo::warnings)
