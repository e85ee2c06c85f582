#include "dds_transport/transport_qos.h"

#include <gtest/gtest.h>

#include <chrono>
#include <atomic>
#include <memory>
#include <sstream>
#include <thread>
#include <stdexcept>
#include <string>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "dds_transport/topics.h"
#include "test_domain.h"

namespace exo::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

const std::string shipped_profiles = std::string{EXO_SOURCE_DIR} + "/idl/qos_profiles.xml";

fdds::DomainParticipantFactory* factory_with_profiles() {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  EXPECT_EQ(factory->load_XML_profiles_file(shipped_profiles), ReturnCode_t::RETCODE_OK);
  return factory;
}

fdds::DomainParticipantQos shipped_participant_qos() {
  fdds::DomainParticipantQos qos;
  EXPECT_EQ(factory_with_profiles()->get_participant_qos_from_profile(profile::participant, qos),
            ReturnCode_t::RETCODE_OK);
  return qos;
}

template <class Descriptor>
int count_of(const fdds::DomainParticipantQos& qos) {
  int n = 0;
  for (const auto& t : qos.transport().user_transports) n += std::dynamic_pointer_cast<Descriptor>(t) != nullptr;
  return n;
}

TEST(TransportChoice, ReadsTheThreeSpellingsAndNothingElse) {
  for (const auto kind : {TransportKind::automatic, TransportKind::shm, TransportKind::udp}) {
    EXPECT_EQ(parse_transport(to_string(kind)), kind);
  }
  EXPECT_EQ(parse_transport("auto"), TransportKind::automatic);
  EXPECT_FALSE(parse_transport("UDP"));
  EXPECT_FALSE(parse_transport("tcp"));
  EXPECT_FALSE(parse_transport(""));
}

TEST(TransportChoice, ReadsADiscoveryServerAndNamesWhatIsWrong) {
  EXPECT_EQ(parse_discovery_server("10.0.0.1:11811", "--discovery-server"), (DiscoveryServer{"10.0.0.1", 11811}));
  EXPECT_EQ(parse_discovery_server("plant-pc:14520", "x"), (DiscoveryServer{"plant-pc", 14520}));
  EXPECT_EQ(to_string(DiscoveryServer{"10.0.0.1", 11811}), "10.0.0.1:11811");
  for (const char* bad : {"10.0.0.1", "10.0.0.1:", ":11811", "10.0.0.1:0", "10.0.0.1:65536", "10.0.0.1:port",
                          "a b:11811"}) {
    try {
      (void)parse_discovery_server(bad, "--discovery-server");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string{e.what()}.find("--discovery-server: '" + std::string{bad} + "'"), std::string::npos)
          << e.what();
    }
  }
}

TEST(TransportQos, AutoKeepsTheProfilesTransports) {
  const fdds::DomainParticipantQos profile = shipped_participant_qos();
  fdds::DomainParticipantQos qos = profile;
  apply_transport(qos, TransportKind::automatic, std::nullopt);
  EXPECT_EQ(qos.transport().user_transports.size(), profile.transport().user_transports.size());
  EXPECT_EQ(count_of<UDPv4TransportDescriptor>(qos), count_of<UDPv4TransportDescriptor>(profile));
  EXPECT_EQ(qos.transport().use_builtin_transports, profile.transport().use_builtin_transports);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.discoveryProtocol,
            profile.wire_protocol().builtin.discovery_config.discoveryProtocol);
}

TEST(TransportQos, UdpLeavesOnlyUdpv4AndNoBuiltinTransports) {
  // A profile with the builtin transports and an SHM one: udp must drop both.
  fdds::DomainParticipantQos qos;
  qos.transport().use_builtin_transports = true;
  qos.transport().user_transports.push_back(std::make_shared<SharedMemTransportDescriptor>());
  apply_transport(qos, TransportKind::udp, std::nullopt);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1U);
  EXPECT_EQ(count_of<UDPv4TransportDescriptor>(qos), 1);

  // The shipped profile's own UDPv4 descriptor (and its tuning) is kept rather than replaced.
  fdds::DomainParticipantQos shipped = shipped_participant_qos();
  const auto before = shipped.transport().user_transports;
  apply_transport(shipped, TransportKind::udp, std::nullopt);
  ASSERT_EQ(shipped.transport().user_transports.size(), 1U);
  EXPECT_EQ(shipped.transport().user_transports.front(), before.front());
}

TEST(TransportQos, ShmLeavesOnlySharedMemory) {
  fdds::DomainParticipantQos qos = shipped_participant_qos();
  ASSERT_GT(count_of<UDPv4TransportDescriptor>(qos), 0);
  apply_transport(qos, TransportKind::shm, std::nullopt);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1U);
  EXPECT_EQ(count_of<SharedMemTransportDescriptor>(qos), 1);
}

TEST(TransportQos, DiscoveryServerMakesAClientOfServerIdZero) {
  fdds::DomainParticipantQos qos = shipped_participant_qos();
  apply_transport(qos, TransportKind::udp, DiscoveryServer{"127.0.0.1", 14520});
  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1U);
  const auto& server = discovery.m_DiscoveryServers.front();
  eprosima::fastrtps::rtps::GuidPrefix_t expected;
  std::istringstream(eprosima::fastdds::rtps::DEFAULT_ROS2_SERVER_GUIDPREFIX) >> expected;
  EXPECT_EQ(server.guidPrefix, expected);
  ASSERT_EQ(server.metatrafficUnicastLocatorList.size(), 1U);
  const auto& locator = *server.metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(locator.kind, LOCATOR_KIND_UDPv4);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::getPhysicalPort(locator), 14520);
}

TEST(TransportQos, DiscoveryServerNamesResolveAndShmCannotReachOne) {
  fdds::DomainParticipantQos qos = shipped_participant_qos();
  apply_transport(qos, TransportKind::automatic, DiscoveryServer{"localhost", 11811});
  const auto& locator = *qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers.front()
                             .metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");

  fdds::DomainParticipantQos shm = shipped_participant_qos();
  EXPECT_THROW(apply_transport(shm, TransportKind::shm, DiscoveryServer{"127.0.0.1", 11811}), std::invalid_argument);
  fdds::DomainParticipantQos unknown = shipped_participant_qos();
  EXPECT_THROW(apply_transport(unknown, TransportKind::udp, DiscoveryServer{"no-such-host.invalid", 11811}),
               std::invalid_argument);
}

TEST(TransportQos, UdpTurnsDataSharingOffOnEveryEndpointOthersKeepTheProfile) {
  auto* factory = factory_with_profiles();
  (void)factory;
  // Writer and reader QoS come from the profiles through a participant's publisher/subscriber.
  DdsParticipant participant(ParticipantOptions::named("", testing::private_domain_id()));
  fdds::DataWriterQos writer_profile;
  ASSERT_EQ(participant.publisher()->get_datawriter_qos_from_profile(profile::control_writer, writer_profile),
            ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(writer_profile.data_sharing().kind(), fdds::DataSharingKind::AUTO);
  fdds::DataReaderQos off_profile;
  ASSERT_EQ(participant.subscriber()->get_datareader_qos_from_profile(profile::command_reader, off_profile),
            ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(off_profile.data_sharing().kind(), fdds::DataSharingKind::OFF);

  const auto writer_kind = [&](TransportKind kind) {
    fdds::DataWriterQos qos = writer_profile;
    apply_transport(qos, kind);
    return qos.data_sharing().kind();
  };
  const auto reader_kind = [&](const fdds::DataReaderQos& profile_qos, TransportKind kind) {
    fdds::DataReaderQos qos = profile_qos;
    apply_transport(qos, kind);
    return qos.data_sharing().kind();
  };
  fdds::DataReaderQos auto_reader;
  ASSERT_EQ(participant.subscriber()->get_datareader_qos_from_profile(profile::control_reader, auto_reader),
            ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(writer_kind(TransportKind::automatic), fdds::DataSharingKind::AUTO);
  EXPECT_EQ(writer_kind(TransportKind::shm), fdds::DataSharingKind::AUTO);
  EXPECT_EQ(writer_kind(TransportKind::udp), fdds::DataSharingKind::OFF);
  EXPECT_EQ(reader_kind(auto_reader, TransportKind::automatic), fdds::DataSharingKind::AUTO);
  EXPECT_EQ(reader_kind(auto_reader, TransportKind::shm), fdds::DataSharingKind::AUTO);
  EXPECT_EQ(reader_kind(auto_reader, TransportKind::udp), fdds::DataSharingKind::OFF);
  for (const auto kind : {TransportKind::automatic, TransportKind::shm, TransportKind::udp}) {
    EXPECT_EQ(reader_kind(off_profile, kind), fdds::DataSharingKind::OFF) << to_string(kind);
  }
}

/// Two participants of one transport on a private domain: their writer and reader match and a
/// sample gets through.
void expect_delivery(TransportKind kind) {
  ParticipantOptions options = ParticipantOptions::named("", testing::private_domain_id());
  options.transport = kind;
  DdsParticipant writing(options);
  DdsParticipant reading(options);
  EXPECT_EQ(writing.transport(), kind);
  std::atomic<int> received{0};
  Reader<exo_msgs::JointMeasurement> reader(reading, profile::control_reader,
                                            [&](const exo_msgs::JointMeasurement&) { received.fetch_add(1); });
  Writer<exo_msgs::JointMeasurement> writer(writing, profile::control_writer);
  ASSERT_TRUE(writer.wait_for_matched(1, std::chrono::seconds(10))) << to_string(kind);
  ASSERT_TRUE(reader.wait_for_matched(1, std::chrono::seconds(10))) << to_string(kind);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (received.load() == 0 && std::chrono::steady_clock::now() < give_up) {
    EXPECT_TRUE(writer.write(exo_msgs::JointMeasurement{}));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(received.load(), 0) << to_string(kind);
}

TEST(TransportQos, EachTransportMatchesAndDeliversOnOneHost) {
  expect_delivery(TransportKind::udp);
  expect_delivery(TransportKind::shm);
}

TEST(TransportQos, ParticipantSaysWhichTransportItUses) {
  ParticipantOptions options = ParticipantOptions::named("", testing::private_domain_id());
  options.transport = TransportKind::udp;
  DdsParticipant udp(options);
  EXPECT_EQ(udp.where(), "domain " + std::to_string(testing::private_domain_id()) + ", transport udp");
  EXPECT_EQ(udp.unmatched_hint(), "");
  options.transport = TransportKind::shm;
  DdsParticipant shm(options);
  EXPECT_NE(shm.where().find("transport shm (this host only)"), std::string::npos);
  EXPECT_NE(shm.unmatched_hint().find("only processes on this host can match"), std::string::npos);
}

}  // namespace
}  // namespace exo::dds
