#pragma once
/// Who is on a domain: joins it with a participant that has no endpoints (so no exo process
/// counts it as a peer), listens for `listen` and returns every other participant discovered,
/// with what identifies its host and its build. For exo-doctor. This header does not include Fast DDS.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "dds_transport/participant.h"

namespace exo::dds {

struct DiscoveredParticipant {
  std::string name;                       ///< its participant name ("plant", "exo-doctor", ...)
  std::string guid_prefix;                ///< "01.0f.HH.HH.PP.PP.…" (12 bytes, hex)
  std::uint16_t host_id = 0;              ///< prefix bytes 2-3: Fast DDS's host id
  std::uint16_t pid16 = 0;                ///< prefix bytes 4-5 (little endian): the low bits of its pid
  std::vector<std::string> ipv4_unicast;  ///< its unicast UDPv4 locators' addresses
  bool shared_memory = false;             ///< it offers a shared-memory locator
  std::string build_identity;             ///< its USER_DATA (build_identity() for an exo process)
  std::string device;                     ///< its device_property (topics.h); "" if it announces none
};

struct ParticipantScan {
  std::string own_guid_prefix;
  std::uint16_t own_host_id = 0;
  std::vector<DiscoveredParticipant> others;  ///< as discovered, in order; none removed
};

/// Throws DdsSetupError (or std::invalid_argument for a bad domain) as DdsParticipant does.
[[nodiscard]] ParticipantScan scan_participants(const ParticipantOptions& options, std::chrono::milliseconds listen);

}  // namespace exo::dds
