#include "dds_transport/participant.h"
#include "shm_cleanup/shm_cleanup.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <system_error>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include "dds_security/keystore.h"
#include "dds_transport/topics.h"
#include "dds_transport/transport_qos.h"

#ifndef EXO_QOS_DEFAULT_FILE
#error "EXO_QOS_DEFAULT_FILE must be defined by the build (components/dds_transport/CMakeLists.txt)"
#endif

namespace exo::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// The UDP port formula of the RTPS spec (7400 + 250·domain + offsets) overflows 65535 above 232.
constexpr int max_domain_id = 232;

int parse_domain_id(const char* text, const char* source) {
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || value < 0 || value > max_domain_id) {
    throw std::invalid_argument(std::string{source} + ": domain id must be an integer in [0, 232], got '" + text + "'");
  }
  return static_cast<int>(value);
}

/// The largest RTPS message with security: room for the handshake with a margin.
constexpr std::uint32_t secure_max_message_size = 16384;

/// The DDS Security plugins and the role's files (checked first, so a refusal names the file; Fast
/// DDS itself only logs "security initialization failed"). The properties are local: not propagated.
void apply_security(fdds::DomainParticipantQos& qos, const std::string& keystore, const std::string& role) {
  security::ParticipantFiles files;
  try {
    files = security::participant_files(keystore, role);
  } catch (const security::SecurityError& e) {
    throw std::invalid_argument(std::string{"--security: "} + e.what());
  }
  auto& properties = qos.properties().properties();
  const auto add = [&properties](const char* name, const std::string& value) { properties.emplace_back(name, value); };
  const auto uri = [](const std::filesystem::path& file) { return "file://" + file.string(); };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.certificate));
  add("dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.permissions_ca));
  add("dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance));
  add("dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  // The authentication handshake (certificate, signed permissions, DH key: ~4.5 kB) must fit one
  // RTPS message, which Fast DDS bounds by the smallest transport's maxMessageSize; the profile's
  // 1400 bytes (no IP fragmentation at MTU 1500) would refuse every handshake. Control samples stay
  // far below either bound (docs/security.md, "Cost").
  for (auto& transport : qos.transport().user_transports) {
    if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(transport)) {
      udp->maxMessageSize = std::max<std::uint32_t>(udp->maxMessageSize, secure_max_message_size);
    }
  }
}

}  // namespace

int resolve_domain_id(std::optional<int> requested) {
  if (requested) {
    if (*requested < 0 || *requested > max_domain_id) {
      throw std::invalid_argument("domain_id: must be in [0, 232], got " + std::to_string(*requested));
    }
    return *requested;
  }
  if (const char* env = std::getenv(domain_id_env); env != nullptr && *env != '\0') {
    return parse_domain_id(env, domain_id_env);
  }
  return 0;
}

std::string resolve_qos_file(const std::string& requested) {
  if (!requested.empty()) {
    return requested;
  }
  if (const char* env = std::getenv(qos_file_env); env != nullptr && *env != '\0') {
    return env;
  }
  // An installed exo (cmake --install, the Debian package) has the file beside its binaries, in
  // <prefix>/share/exo; a build tree has no such folder and uses the source tree's copy.
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share" / "exo" / "qos_profiles.xml";
    if (std::filesystem::is_regular_file(installed, error)) return installed.string();
  }
  return EXO_QOS_DEFAULT_FILE;
}

std::optional<std::string> unused_default_profiles_warning(const char* env_value, const std::string& qos_file) {
  if (env_value == nullptr || *env_value == '\0') return std::nullopt;
  std::error_code error;
  if (std::filesystem::equivalent(env_value, qos_file, error)) return std::nullopt;
  return std::string{"warning: FASTDDS_DEFAULT_PROFILES_FILE='"} + env_value +
         "' is not used: exo takes every profile by name from '" + qos_file +
         "' (set EXO_QOS_FILE or --qos to use another file)";
}

#ifndef EXO_BUILD_IDENTITY
#error "EXO_BUILD_IDENTITY must be defined by the build (components/dds_transport/CMakeLists.txt)"
#endif
const char* build_identity() noexcept { return EXO_BUILD_IDENTITY; }

DdsParticipant::DdsParticipant(const ParticipantOptions& options)
    : domain_id_(resolve_domain_id(options.domain_id)),
      qos_file_(resolve_qos_file(options.qos_file)),
      device_(options.device),
      transport_(options.transport),
      discovery_server_(options.discovery_server) {
  // Fast DDS matches partition names as fnmatch patterns: a wildcard would join other devices'
  // partitions. The processes check the full rule (scenario.h, device_name_problem) first.
  if (device_.empty() || device_.find_first_of("*?[]\\") != std::string::npos) {
    throw std::invalid_argument("device: must be a name without wildcards, got '" + device_ + "'");
  }
  if (!std::filesystem::is_regular_file(qos_file_)) {
    throw DdsSetupError("qos_file: no such file '" + qos_file_ + "'");
  }
  static std::atomic<bool> warned{false};
  if (const auto warning = unused_default_profiles_warning(std::getenv("FASTDDS_DEFAULT_PROFILES_FILE"), qos_file_);
      warning && !warned.exchange(true)) {
    std::cerr << "exo: " << *warning << "\n";
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Profiles first: QoS taken before loading would be the library defaults.
  // load_profiles() consumes the implicit default files once, so a later call cannot override ours.
  factory->load_profiles();
  if (factory->load_XML_profiles_file(qos_file_) != ReturnCode_t::RETCODE_OK) {
    throw DdsSetupError("qos_file: Fast DDS could not load '" + qos_file_ + "'");
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile::participant, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsSetupError(std::string{"qos_file: no participant profile '"} + profile::participant + "' in " + qos_file_);
  }
  if (!options.name.empty()) {
    qos.name(options.name);
  }
  // Propagated in discovery, so a tool on the domain can tell the devices' participants apart.
  qos.properties().properties().emplace_back(device_property, device_, true);
  // On top of the profile: the transports, data-sharing and discovery the command line chose.
  apply_transport(qos, transport_, discovery_server_);
  if (options.security_dir) {
    security_role_ = options.security_role.empty() ? options.name : options.security_role;
    apply_security(qos, *options.security_dir, security_role_);
  }
  const std::string identity = build_identity();
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(identity.begin(), identity.end()));
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id_), qos, options.listener);
  if (participant_ == nullptr) {
    if (secure()) {
      throw DdsSetupError("--security: Fast DDS refused the keystore " + *options.security_dir + " on " + where() +
                          " (is the domain among those its governance and permissions grant? exo-security check " +
                          *options.security_dir + ")");
    }
    throw DdsSetupError("domain_id: could not create a participant on " + where());
  }
  const std::string partition = device_partition(device_);
  fdds::PublisherQos publisher_qos = participant_->get_default_publisher_qos();
  publisher_qos.partition().push_back(partition.c_str());
  fdds::SubscriberQos subscriber_qos = participant_->get_default_subscriber_qos();
  subscriber_qos.partition().push_back(partition.c_str());
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsSetupError("participant: could not create its publisher/subscriber");
  }
}

DdsParticipant::~DdsParticipant() {
  std::vector<detail::Endpoint*> remaining;
  {
    const std::lock_guard lock(mutex_);
    remaining.swap(endpoints_);
  }
  // Endpoints still alive lose their entity here instead of keeping dangling pointers.
  for (auto* endpoint : remaining) {
    endpoint->destroy_entity();
  }
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  // Fast DDS 2.9 often leaves lock-less port files behind even on a clean shutdown when peers
  // stop at slightly different times; the last process out removes what nobody uses any more.
  (void)shm::remove_stale_fastdds_files();
}

std::string DdsParticipant::where() const {
  std::string text = "domain " + std::to_string(domain_id_) + ", transport " + to_string(transport_);
  if (transport_ == TransportKind::shm) text += " (this host only)";
  if (discovery_server_) text += ", discovery server " + to_string(*discovery_server_);
  if (secure()) text += ", secure as " + security_role_;
  return text;
}

std::string DdsParticipant::unmatched_hint() const {
  if (transport_ != TransportKind::shm) return "";
  return "; with --transport shm only processes on this host can match (use auto or udp across hosts)";
}

fdds::Topic* DdsParticipant::topic(const std::string& name, detail::TypeFactory make_type) {
  const std::lock_guard lock(mutex_);
  fdds::TypeSupport type{make_type()};
  if (const auto found = topics_.find(name); found != topics_.end()) {
    if (found->second->get_type_name() != type.get_type_name()) {
      throw DdsSetupError("topic '" + name + "' already has type " + found->second->get_type_name());
    }
    return found->second;
  }
  if (participant_->find_type(type.get_type_name()).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw DdsSetupError("type " + type.get_type_name() + ": registration failed");
  }
  auto* created = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (created == nullptr) {
    throw DdsSetupError("topic '" + name + "': creation failed");
  }
  topics_.emplace(name, created);
  return created;
}

void DdsParticipant::attach(detail::Endpoint* endpoint) {
  const std::lock_guard lock(mutex_);
  endpoints_.push_back(endpoint);
}

void DdsParticipant::detach(detail::Endpoint* endpoint) noexcept {
  const std::lock_guard lock(mutex_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), endpoint), endpoints_.end());
}

}  // namespace exo::dds
