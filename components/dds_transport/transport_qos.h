#pragma once
/// Applies a process's transport choice (transport_choice.h) on top of the QoS its profiles gave:
/// the participant's transports and discovery, and each reader's and writer's data-sharing
/// (docs/dds.md, "Transports"). Used by DdsParticipant and the endpoints; this header only
/// forward-declares the Fast DDS QoS classes.

#include <optional>

#include "dds_transport/transport_choice.h"

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace exo::dds {

/// `auto` keeps the profile's transports; `udp` keeps only its UDPv4 transports (a default UDPv4
/// one if it has none) and no builtin ones; `shm` likewise with the shared-memory transport. With
/// `server`, the participant is a Discovery Server CLIENT of it (the GUID prefix of
/// `fastdds discovery -i 0`, its UDPv4 locator). Throws std::invalid_argument for `shm` with a
/// server (a shared-memory participant cannot reach its UDP port) or an address that does not
/// resolve to IPv4.
void apply_transport(eprosima::fastdds::dds::DomainParticipantQos& qos, TransportKind kind,
                     const std::optional<DiscoveryServer>& server);
/// `udp`: data-sharing off; otherwise as the profile says.
void apply_transport(eprosima::fastdds::dds::DataWriterQos& qos, TransportKind kind);
void apply_transport(eprosima::fastdds::dds::DataReaderQos& qos, TransportKind kind);

}  // namespace exo::dds
