#pragma once
/// Which transports a process's participant uses (--transport) and the Discovery Server it may be
/// a client of (--discovery-server), as a process's command line spells them (docs/dds.md,
/// "Transports"). This header does not include Fast DDS; transport_qos.h applies the choice.

#include <optional>
#include <string>
#include <string_view>

namespace exo::dds {

enum class TransportKind {
  automatic,  ///< "auto": the QoS profiles' choice (UDPv4, data-sharing between processes on one host)
  shm,        ///< "shm": the shared-memory transport only; data-sharing as the profiles say; one host only
  udp,        ///< "udp": UDPv4 only, data-sharing off on every reader and writer
};

/// "auto" | "shm" | "udp"; nullopt for anything else.
[[nodiscard]] std::optional<TransportKind> parse_transport(std::string_view text) noexcept;
/// The spelling parse_transport() reads.
[[nodiscard]] const char* to_string(TransportKind kind) noexcept;
/// The values --transport takes, for help texts and errors: "auto, shm, udp".
inline constexpr char transport_values[] = "auto, shm, udp";

/// A Fast DDS Discovery Server started as `fastdds discovery -i 0 -l <address> -p <port>`.
struct DiscoveryServer {
  std::string address;  ///< an IPv4 address or a host name (resolved when the participant is made)
  int port = 11811;

  friend bool operator==(const DiscoveryServer&, const DiscoveryServer&) = default;
};

/// "ADDRESS:PORT" (the port 1..65535). Throws std::invalid_argument naming `source` (e.g.
/// "--discovery-server") and what is wrong.
[[nodiscard]] DiscoveryServer parse_discovery_server(const std::string& text, std::string_view source);
/// "ADDRESS:PORT".
[[nodiscard]] std::string to_string(const DiscoveryServer& server);

}  // namespace exo::dds
