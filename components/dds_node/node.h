#pragma once
/// What every exo process shares: its command line (scenario, domain, run mode, QoS file,
/// real-time options), the status heartbeat it publishes, and the view of its peers' statuses
/// used to start together and to end together.

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "dds_transport/endpoint.h"
#include "dds_transport/wire_capture.h"
#include "process_support/node_counters.h"
#include "process_support/peer_statuses.h"
#include "process_support/transport.h"
#include "realtime/realtime_options.h"
#include "scenario/scenario.h"

namespace CLI {
class App;
}

namespace exo {

struct NodeOptions {
  std::string scenario_path;
  std::optional<int> domain_id;
  std::string mode;  ///< "" = the scenario's distributed.mode
  std::string qos_file;
  double peer_timeout_s = 30.0;  ///< how long to wait for peers at start
  rt::RealtimeOptions realtime;  ///< rt::add_realtime_options()
  bool no_monitor = false;  ///< run without exo-monitor (no waiting for it, nothing logged)
  /// --device, else the scenario's distributed.device; load_node_scenario() sets it to the device
  /// in effect, whose partition every endpoint of the process is in (participant_options).
  std::optional<std::string> device;
  dds::TransportKind transport = dds::TransportKind::automatic;  ///< --transport auto|shm|udp
  std::optional<dds::DiscoveryServer> discovery_server;           ///< --discovery-server ADDRESS:PORT
  /// How long a pinned peer that went away, and is not dead on this host, is waited for before
  /// this process ends as peer lost (docs/dds.md, "Reconnection"). 0: not waited for.
  double reconnect_timeout_s = 60.0;
  /// --security DIR: the keystore (exo-security create) this process authenticates with, as the
  /// role of its name; unset: no DDS Security (docs/security.md).
  std::optional<std::string> security_dir;
};

/// Adds the shared options to a CLI11 app (the real-time ones through rt::add_realtime_options).
void add_node_options(CLI::App& app, NodeOptions& options);
/// Loads the scenario, applies --mode and --device, and records the device in effect in
/// options.device. Throws ScenarioError / std::invalid_argument naming what is wrong.
Scenario load_node_scenario(NodeOptions& options);
/// Adds --transport and --discovery-server (also for the tools that make a participant: exo-estop,
/// exo-doctor). A bad value is a parse error naming the option (exit 2).
void add_transport_options(CLI::App& app, dds::TransportKind& transport,
                           std::optional<dds::DiscoveryServer>& discovery_server);
/// Adds --security DIR (every program that makes a participant).
void add_security_option(CLI::App& app, std::optional<std::string>& security_dir);
[[nodiscard]] inline const rt::RealtimeOptions& realtime_options(const NodeOptions& options) noexcept {
  return options.realtime;
}
/// The participant settings of process `name` from its command line (domain, QoS file, device).
dds::ParticipantOptions participant_options(const std::string& name, const NodeOptions& options);
/// The QoS profile names of the control path and of the plant's sample log for a run mode.
struct NodeProfiles {
  const char* control_writer;
  const char* control_reader;           ///< the controller's: the newest estimate only
  const char* control_reader_in_order;  ///< the observer's: every sample of a burst
  const char* command_reader;           ///< the plant's: every command in order; in real time never data-sharing
  const char* log_writer;
  const char* log_reader;
};
NodeProfiles profiles_for(RunMode mode) noexcept;

/// A process's presence on the domain: publishes its status about once a second and on every
/// state change (a thread of its own, never the control loop's), and listens to everyone else's.
class NodePresence final : public PeerDirectory {
 public:
  NodePresence(dds::DdsParticipant& participant, std::string name, const NodeCounters& counters);
  ~NodePresence();
  NodePresence(const NodePresence&) = delete;
  NodePresence& operator=(const NodePresence&) = delete;

  void set_state(exo_msgs::ProcessState state);
  /// The real-time settings in effect (exo::rt::describe()), reported in every status with
  /// " transport=<kind>" (and " secure" with DDS Security) appended.
  void set_realtime_settings(const std::string& description);
  /// What the statuses report as the settings: the description with " transport=<kind>".
  [[nodiscard]] std::string reported_settings();
  [[nodiscard]] const PeerStatuses& peers() const noexcept { return peers_; }
  /// The device and domain of its participant, for the lines that name them.
  [[nodiscard]] const std::string& device() const noexcept { return device_; }
  [[nodiscard]] int domain_id() const noexcept { return domain_id_; }
  /// This process's own participant (its status writer's GUID): whose host a peer is compared with.
  [[nodiscard]] const SampleSource& own_participant() const noexcept { return own_; }
  /// Status writers matched now (this process's own among them).
  [[nodiscard]] int status_writers_matched() const noexcept { return reader_.matched_count(); }
  /// Statuses named `name` count only from the participant of `endpoint` (PeerStatuses::trust).
  void trust(const std::string& name, const SampleSource& endpoint) { peers_.trust(name, endpoint); }
  void report_state(exo_msgs::ProcessState state) override { set_state(state); }
  [[nodiscard]] std::optional<exo_msgs::ProcessStatus> latest(std::string_view name) const override {
    return peers_.latest(std::string(name));
  }
  [[nodiscard]] std::optional<std::int64_t> last_heard_ns(std::string_view name) const override {
    return peers_.last_heard_ns(std::string(name));
  }
  [[nodiscard]] std::uint64_t spoofed_statuses() const override { return peers_.spoofed(); }
  [[nodiscard]] std::optional<ClockOffset> clock_offset(std::string_view name) const override {
    return peers_.clock_offset(std::string(name));
  }
  [[nodiscard]] std::optional<ClockOffset> exchanged_clock_offset(std::string_view name) const override {
    return peers_.exchanged_clock_offset(std::string(name));
  }
  /// Statuses the transport refused to send (also counted in every status's failed_writes).
  [[nodiscard]] std::uint64_t failed_status_writes() const noexcept { return failed_status_writes_.load(); }
  /// Called on the listener thread with every status received (its own and spoofed ones too),
  /// after the directory took it; dds::captured_wire_bytes() is its payload there (a recorder's).
  using StatusTap = std::function<void(const exo_msgs::ProcessStatus&, const SampleSource&)>;
  void set_status_tap(StatusTap tap) {
    std::lock_guard lock(tap_mutex_);
    status_tap_ = std::move(tap);
  }
  /// Waits until every named peer reported RUNNING (or later); false on timeout or stop signal.
  bool wait_for_running(const std::vector<std::string>& names, std::chrono::duration<double> timeout) const;

 private:
  void publish();
  void heartbeat_loop();

  std::string name_;
  std::string device_;
  int domain_id_;
  SampleSource own_;
  const NodeCounters& counters_;
  dds::TransportKind transport_;
  bool secure_;
  PeerStatuses peers_;
  dds::Writer<exo_msgs::ProcessStatus> writer_;
  std::mutex tap_mutex_;  // statuses come about once a second per peer: never contended in practice
  StatusTap status_tap_;
  dds::Reader<exo_msgs::ProcessStatus, dds::WireCapturing<exo_msgs::ProcessStatusPubSubType>> reader_;
  std::atomic<int> state_{exo_msgs::PROCESS_STARTING};
  std::array<char, 64> realtime_settings_{};
  std::mutex publish_mutex_;
  std::atomic<std::uint64_t> failed_status_writes_{0};
  std::atomic<bool> stop_{false};
  std::thread heartbeat_;
};

/// After the run: keeps this process's writers alive until the monitor (if one is there) has ended,
/// at most `limit`, so reliable samples still in flight to it are delivered (lockstep logs must be
/// complete). Returns at once on a stop signal, and once the monitor's statuses stayed away
/// plant_status_silence_limit (a killed or stopped monitor is not waited for).
void linger_for_monitor(const NodePresence& presence, std::chrono::duration<double> limit = std::chrono::seconds(10));

/// How long after the match the pinned peer's first status may take (statuses go out on every
/// state change and once a second; discovery of the status topic can trail the control topics').
inline constexpr std::chrono::seconds pinned_status_wait{5};

/// The refusal if the statuses heard within `wait` (or once every matched status writer other than
/// this process's own was heard) show another process of role `name` (another pid) on the domain:
/// for a check before this process subscribes to anything it could disturb.
std::optional<std::string> another_of_this_role(const NodePresence& presence, const std::string& name,
                                                const std::string& program, std::chrono::milliseconds wait);

/// The refusal if `pinned_peer` (its status pinned to the matched endpoint's participant) sent no
/// status within pinned_status_wait: a match alone does not start a process.
std::optional<std::string> silent_peer(const NodePresence& presence, const std::string& pinned_peer);

/// After the peers were pinned at the start: the refusal (a message) if the statuses show a second
/// system on the domain: a status named `name` from another process (another pid), i.e. a second
/// process of this role; or the pinned `pinned_peer` already in a run (its status counts samples
/// processed or a run start), which it only is once its own peers were there, so this process
/// would be a second one. Waits at most 1 s for the status of `pinned_peer` and one from every
/// status writer matched (each process sends one as it starts, kept for late joiners: they arrive
/// a moment after the endpoints matched). Also silent_peer()'s refusal for `pinned_peer`.
std::optional<std::string> second_system_on_domain(const NodePresence& presence, const std::string& name,
                                                   const std::string& program, const std::string& pinned_peer);

/// The start of a reactive process (observer, controller): waits up to --peer-timeout until
/// `matched(timeout)` holds (its reader and writer matched their peers), then reports RUNNING and
/// returns nullopt. Otherwise prints "<program>: error: <peers> did not match within T s on domain
/// D", reports FAILED and returns the exit code: 3, or 130 after SIGINT/SIGTERM. Once matched,
/// `check()` (if given) may refuse the peers it matched (e.g. two writers where one belongs):
/// its message is printed as "<program>: error: <message>", 3 returned, and no FAILED is
/// reported: a refused process never joined a run, and a FAILED under its name would end the
/// running system's peers that go by the name (docs/safety.md, "A second system").
std::optional<int> start_when_matched(NodePresence& presence, const dds::DdsParticipant& participant,
                                      const NodeOptions& options, const std::string& program,
                                      const std::string& peers,
                                      const std::function<bool(std::chrono::nanoseconds)>& matched,
                                      const std::function<std::optional<std::string>()>& check = {});

/// A pinned peer that serve_until_plant_ends() watches, beside the plant's statuses.
struct WatchedPeer {
  std::string name;          ///< its status name ("plant", "observer")
  SampleSource participant;  ///< any endpoint of its pinned participant (the host and pid check)
  /// Its input writer's rule: the message once it holds (unmatched for the confirmation time) and
  /// since when (steady ns) the writer was not alive; nullopt while it does not hold.
  std::function<std::optional<std::pair<std::string, std::int64_t>>()> writer_lost;
  /// True while its writer is matched and alive again (the same GUID).
  std::function<bool()> writer_alive;
};

/// The rest of a reactive process's life (observer, controller), whose work happens in its DDS
/// listener: waits until the plant ended (or a stop signal, or a peer lost for good), reports
/// FINISHED (FAILED on a lost peer), lingers for the monitor, prints the counters ("<program>: N
/// samples, lost L, stale S, non-finite F, failed writes W (statuses X), foreign …"). `poll()`
/// runs every 20 ms (e.g. the one warning about a foreign writer).
///
/// A peer is lost once `peers`' writer rule holds or, for the plant, its statuses stayed away
/// plant_status_silence_limit. A lost peer on this host whose process is gone ends this one at
/// once; any other is waited for up to options.reconnect_timeout_s (PeerReconnect,
/// process_support/peer_reconnect.h), with one line when it is lost and one when it is back; a
/// peer lost before the first sample is never waited for (it refused its own start).
/// Returns the exit code: 0, 4 on a lost peer (3 if it was lost before the first sample: neither
/// started), or 130 after SIGINT/SIGTERM.
int serve_until_plant_ends(NodePresence& presence, const NodeCounters& counters, const NodeOptions& options,
                           const std::string& program, const std::vector<WatchedPeer>& peers,
                           const std::function<void()>& poll = {});

}  // namespace exo
