# The live server: the Foxglove WebSocket protocol and a static HTTP file server on one port, fed
# by publish() off the control path (exo-monitor). Boost.Beast/Asio header-only (Debian
# libboost-dev), nlohmann_json for the protocol's JSON. No DDS.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
exo_component(live_server SOURCES live_server.cpp protocol.cpp bind_endpoint.cpp
  PRIVATE_DEPS Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
