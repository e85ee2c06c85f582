#include "dds_transport/participant_scan.h"

#include <cstdio>
#include <mutex>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/Locator.h>

#include "dds_transport/topics.h"

namespace exo::dds {

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

std::string prefix_text(const rtps::GuidPrefix_t& prefix) {
  std::string text;
  char byte[4];
  for (unsigned i = 0; i < rtps::GuidPrefix_t::size; ++i) {
    std::snprintf(byte, sizeof byte, i == 0 ? "%02x" : ".%02x", static_cast<unsigned>(prefix.value[i]));
    text += byte;
  }
  return text;
}

std::uint16_t host_id_of(const rtps::GuidPrefix_t& prefix) {
  return static_cast<std::uint16_t>((prefix.value[2] << 8) | prefix.value[3]);
}

class ScanListener final : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    const rtps::ParticipantProxyData& data = info.info;
    DiscoveredParticipant found;
    found.name = data.m_participantName.to_string();
    found.guid_prefix = prefix_text(data.m_guid.guidPrefix);
    found.host_id = host_id_of(data.m_guid.guidPrefix);
    found.pid16 = static_cast<std::uint16_t>(data.m_guid.guidPrefix.value[4] | (data.m_guid.guidPrefix.value[5] << 8));
    for (const auto* list : {&data.metatraffic_locators.unicast, &data.default_locators.unicast}) {
      for (const rtps::Locator_t& locator : *list) {
        if (locator.kind == LOCATOR_KIND_SHM) found.shared_memory = true;
        if (locator.kind != LOCATOR_KIND_UDPv4) continue;
        const std::string address = rtps::IPLocator::toIPv4string(locator);
        bool known = false;
        for (const auto& a : found.ipv4_unicast) known = known || a == address;
        if (!known) found.ipv4_unicast.push_back(address);
      }
    }
    for (const auto& property : data.m_properties) {
      if (property.first() == device_property) found.device = property.second();
    }
    const auto& bytes = data.m_userData.data_vec();
    found.build_identity.assign(bytes.begin(), bytes.end());
    const std::lock_guard lock(mutex_);
    found_.push_back(std::move(found));
  }

  std::vector<DiscoveredParticipant> take() {
    const std::lock_guard lock(mutex_);
    return std::move(found_);
  }

 private:
  std::mutex mutex_;
  std::vector<DiscoveredParticipant> found_;
};

}  // namespace

ParticipantScan scan_participants(const ParticipantOptions& options, std::chrono::milliseconds listen) {
  ScanListener listener;
  ParticipantScan scan;
  {
    ParticipantOptions with_listener = options;
    with_listener.listener = &listener;
    DdsParticipant participant(with_listener);
    const rtps::GuidPrefix_t own = participant.native()->guid().guidPrefix;
    scan.own_guid_prefix = prefix_text(own);
    scan.own_host_id = host_id_of(own);
    std::this_thread::sleep_for(listen);
  }  // the participant (and its discovery thread) is gone before the listener
  scan.others = listener.take();
  return scan;
}

}  // namespace exo::dds
