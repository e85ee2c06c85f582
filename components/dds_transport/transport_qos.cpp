#include "dds_transport/transport_qos.h"

#include <netdb.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace exo::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace {

/// Keeps the profile's transports of type `Descriptor` (their tuning stays), drops every other
/// and the builtin ones; adds a default `Descriptor` if the profile had none.
template <class Descriptor>
void keep_only(fdds::DomainParticipantQos& qos) {
  auto& transports = qos.transport().user_transports;
  transports.erase(std::remove_if(transports.begin(), transports.end(),
                                  [](const auto& t) { return std::dynamic_pointer_cast<Descriptor>(t) == nullptr; }),
                   transports.end());
  if (transports.empty()) transports.push_back(std::make_shared<Descriptor>());
  qos.transport().use_builtin_transports = false;
}

std::string ipv4_of(const std::string& address) {
  if (frtps::IPLocator::isIPv4(address)) return address;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(address.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) {
    throw std::invalid_argument("--discovery-server: '" + address + "' does not resolve to an IPv4 address");
  }
  std::array<char, INET_ADDRSTRLEN> text{};
  const auto* ipv4 = reinterpret_cast<const sockaddr_in*>(found->ai_addr);
  inet_ntop(AF_INET, &ipv4->sin_addr, text.data(), text.size());
  freeaddrinfo(found);
  return text.data();
}

template <class EndpointQos>
void apply_data_sharing(EndpointQos& qos, TransportKind kind) {
  // Data-sharing decides by host id; containers or namespaces sharing one would try it across
  // hosts. `udp` means nothing but UDP, so it is off whatever the profile says.
  if (kind == TransportKind::udp) qos.data_sharing().off();
}

}  // namespace

void apply_transport(fdds::DomainParticipantQos& qos, TransportKind kind, const std::optional<DiscoveryServer>& server) {
  if (server && kind == TransportKind::shm) {
    throw std::invalid_argument("--transport shm: cannot reach the discovery server " + to_string(*server) +
                                " (it listens on UDP): use --transport auto or udp with --discovery-server");
  }
  switch (kind) {
    case TransportKind::automatic:
      break;
    case TransportKind::udp:
      keep_only<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(qos);
      break;
    case TransportKind::shm:
      keep_only<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(qos);
      break;
  }
  if (!server) return;
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
  eprosima::fastdds::rtps::RemoteServerAttributes remote;
  // `fastdds discovery -i 0` takes the well-known prefix of server id 0.
  if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, remote.guidPrefix)) {
    throw std::invalid_argument("--discovery-server: Fast DDS has no GUID prefix for server id 0");
  }
  frtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  frtps::IPLocator::setIPv4(locator, ipv4_of(server->address));
  frtps::IPLocator::setPhysicalPort(locator, static_cast<std::uint16_t>(server->port));
  remote.metatrafficUnicastLocatorList.push_back(locator);
  discovery.m_DiscoveryServers.clear();
  discovery.m_DiscoveryServers.push_back(remote);
}

void apply_transport(fdds::DataWriterQos& qos, TransportKind kind) { apply_data_sharing(qos, kind); }
void apply_transport(fdds::DataReaderQos& qos, TransportKind kind) { apply_data_sharing(qos, kind); }

}  // namespace exo::dds
