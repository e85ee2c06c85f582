#include "dds_transport/transport_choice.h"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace exo::dds {

std::optional<TransportKind> parse_transport(std::string_view text) noexcept {
  if (text == "auto") return TransportKind::automatic;
  if (text == "shm") return TransportKind::shm;
  if (text == "udp") return TransportKind::udp;
  return std::nullopt;
}

const char* to_string(TransportKind kind) noexcept {
  switch (kind) {
    case TransportKind::automatic:
      return "auto";
    case TransportKind::shm:
      return "shm";
    case TransportKind::udp:
      return "udp";
  }
  return "?";
}

DiscoveryServer parse_discovery_server(const std::string& text, std::string_view source) {
  const auto fail = [&](const std::string& reason) {
    throw std::invalid_argument(std::string{source} + ": '" + text + "': " + reason);
  };
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) fail("expected ADDRESS:PORT, e.g. 192.168.1.10:11811");
  const std::string port_text = text.substr(colon + 1);
  errno = 0;
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || errno != 0 || port < 1 || port > 65535) {
    fail("the port must be an integer in [1, 65535]");
  }
  DiscoveryServer server;
  server.address = text.substr(0, colon);
  if (server.address.find_first_of(" \t:") != std::string::npos) fail("expected an IPv4 address or a host name");
  server.port = static_cast<int>(port);
  return server;
}

std::string to_string(const DiscoveryServer& server) { return server.address + ":" + std::to_string(server.port); }

}  // namespace exo::dds
