#pragma once
/// One Fast DDS DomainParticipant with its publisher and subscriber, RAII. Loads the
/// QoS profiles file before any QoS is taken; tears everything down on destruction so a normal
/// exit leaves no /dev/shm files. This header does not include Fast DDS.

#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dds_transport/topics.h"
#include "dds_transport/transport_choice.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantListener;
class Publisher;
class Subscriber;
class Topic;
class TopicDataType;
}  // namespace eprosima::fastdds::dds

namespace exo::dds {

/// A participant, topic or endpoint that Fast DDS would not create (its profiles file unreadable,
/// a profile missing, the domain's ports unavailable): the processes exit with
/// exit_codes::io_error for it, and with bad_input for a bad option or scenario.
class DdsSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  std::string qos_file;          ///< "" -> $EXO_QOS_FILE -> <prefix>/share/exo (installed) -> idl/qos_profiles.xml
  std::optional<int> domain_id;  ///< unset -> $EXO_DOMAIN_ID -> 0
  std::string name;              ///< participant name seen by discovery tools, e.g. "plant"
  /// Whose endpoints these are: its publisher and subscriber are in the partition
  /// device_partition(device) (topics.h) and match only that device's.
  std::string device = default_device;
  /// Told of every participant discovered on the domain (exo-doctor's scan); not owned.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
  TransportKind transport = TransportKind::automatic;  ///< --transport (docs/dds.md, "Transports")
  std::optional<DiscoveryServer> discovery_server;     ///< --discovery-server: be a client of it
  /// --security: the keystore (dds_security/keystore.h) whose files of `security_role` the
  /// participant authenticates, is permitted and encrypts with (docs/security.md); unset: none.
  std::optional<std::string> security_dir;
  std::string security_role;  ///< "" = `name` (plant, observer, controller, monitor); tools give theirs

  [[nodiscard]] static ParticipantOptions named(std::string participant_name, std::optional<int> domain = std::nullopt) {
    ParticipantOptions options;
    options.name = std::move(participant_name);
    options.domain_id = domain;
    return options;
  }
};

/// The domain id in effect: `requested` if set, else $EXO_DOMAIN_ID, else 0.
/// Throws std::invalid_argument naming the source if it is not an integer in [0, 232].
[[nodiscard]] int resolve_domain_id(std::optional<int> requested);
/// The profiles file in effect: `requested` if not empty, else $EXO_QOS_FILE, else the installed
/// copy (<dir of the executable>/../share/exo/qos_profiles.xml) if there is one, else the source tree's.
[[nodiscard]] std::string resolve_qos_file(const std::string& requested);
/// Fast DDS's own FASTDDS_DEFAULT_PROFILES_FILE does not configure exo: every entity takes its
/// profile by name from `qos_file`. The warning that says so when the variable names another file
/// (`env_value` is its value, null if unset); nullopt when there is nothing to say.
[[nodiscard]] std::optional<std::string> unused_default_profiles_warning(const char* env_value,
                                                                         const std::string& qos_file);

namespace detail {
/// Implemented by Writer/Reader internals so the participant can delete them before itself.
class Endpoint {
 public:
  virtual void destroy_entity() noexcept = 0;

 protected:
  Endpoint() = default;
  ~Endpoint() = default;
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;
};
/// Makes a new instance of a generated PubSubType (owned by the caller).
using TypeFactory = eprosima::fastdds::dds::TopicDataType* (*)();
}  // namespace detail

/// What every exo participant announces in its USER_DATA: "exo <version> idl <sha256 prefix of
/// idl/exo.idl>", so a tool on the domain can tell builds whose samples would not agree.
[[nodiscard]] const char* build_identity() noexcept;

class DdsParticipant {
 public:
  /// Throws std::invalid_argument (bad domain id; a keystore file missing, expired, of another
  /// role or not signed by its CA, naming the file) or DdsSetupError (profiles file not loadable,
  /// participant not creatable) naming what failed.
  explicit DdsParticipant(const ParticipantOptions& options = {});
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  [[nodiscard]] int domain_id() const noexcept { return domain_id_; }
  [[nodiscard]] const std::string& qos_file() const noexcept { return qos_file_; }
  [[nodiscard]] const std::string& device() const noexcept { return device_; }
  [[nodiscard]] TransportKind transport() const noexcept { return transport_; }
  [[nodiscard]] const std::optional<DiscoveryServer>& discovery_server() const noexcept { return discovery_server_; }
  /// The role whose keystore files it runs with; "" when not secure.
  [[nodiscard]] const std::string& security_role() const noexcept { return security_role_; }
  [[nodiscard]] bool secure() const noexcept { return !security_role_.empty(); }
  /// For ready lines and errors: "domain 5, transport udp", with ", discovery server A:P" if a
  /// client of one, ", secure as <role>" with security; `shm` adds " (this host only)".
  [[nodiscard]] std::string where() const;
  /// What to add to "peers did not match": with `shm`, that peers on another host never can; else "".
  [[nodiscard]] std::string unmatched_hint() const;

  // For Writer/Reader (endpoint.h) and the participant scan; not needed by process code.
  [[nodiscard]] eprosima::fastdds::dds::DomainParticipant* native() const noexcept { return participant_; }
  [[nodiscard]] eprosima::fastdds::dds::Publisher* publisher() const noexcept { return publisher_; }
  [[nodiscard]] eprosima::fastdds::dds::Subscriber* subscriber() const noexcept { return subscriber_; }
  /// The topic `name` of the type `make_type` makes; registers the type and creates the topic
  /// the first time. Throws std::runtime_error if the name is taken by another type.
  [[nodiscard]] eprosima::fastdds::dds::Topic* topic(const std::string& name, detail::TypeFactory make_type);
  void attach(detail::Endpoint* endpoint);
  void detach(detail::Endpoint* endpoint) noexcept;

 private:
  int domain_id_;
  std::string qos_file_;
  std::string device_;
  TransportKind transport_;
  std::optional<DiscoveryServer> discovery_server_;
  std::string security_role_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<detail::Endpoint*> endpoints_;
};

}  // namespace exo::dds
