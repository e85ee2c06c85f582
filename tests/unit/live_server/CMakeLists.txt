# The live server's pure parts (subprotocol choice, frame header, static paths, the intake ring),
# then the server itself against real Beast WebSocket and HTTP clients over loopback.
find_package(Boost 1.74 REQUIRED)
exo_unit_test(live_server_protocol_test SOURCES protocol_test.cpp sample_intake_test.cpp bind_endpoint_test.cpp
  DEPS exo::live_server)
exo_unit_test(live_server_test SOURCES live_server_test.cpp DEPS exo::live_server Boost::headers nlohmann_json::nlohmann_json)
