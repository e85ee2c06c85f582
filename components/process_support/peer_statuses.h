#pragma once
/// What a process knows of its peers' statuses (ProcessStatus), by name, and from which
/// participant each must come. No Fast DDS: NodePresence (components/dds_node) feeds it from its
/// status reader, InMemoryPeers from a test.

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "exo_msgs/exo.h"
#include "metrics/clock_offset.h"
#include "process_support/transport.h"

namespace exo {

/// How long the plant's statuses may stay away before a process counts it lost (the observer,
/// the controller and the monitor alike): three heartbeats (one a second) missed.
inline constexpr std::chrono::seconds plant_status_silence_limit{3};

/// How long `name`'s statuses have been away at `now_ns` (steady clock, ns), counted from its
/// newest status or from `since_ns` (when this process began to wait for them), whichever is
/// later: a process that never heard a status counts from its own start.
[[nodiscard]] inline std::int64_t status_silence_ns(const PeerDirectory& peers, std::string_view name,
                                                    std::int64_t since_ns, std::int64_t now_ns) {
  return now_ns - std::max(peers.last_heard_ns(name).value_or(since_ns), since_ns);
}

/// The plant is lost once its statuses stayed away longer than plant_status_silence_limit.
[[nodiscard]] inline bool plant_statuses_lost(std::int64_t silence_ns) noexcept {
  return silence_ns > std::chrono::nanoseconds(plant_status_silence_limit).count();
}

/// The latest status of every process on the domain, by name. A name can be pinned to the
/// participant it must come from (trust()): from then on a status with that name from any other
/// participant is ignored and counted as spoofed (docs/design.md, "Peers").
class PeerStatuses {
 public:
  using BootId = std::array<std::uint8_t, 16>;
  /// The roles whose statuses every status echoes, in the order of ProcessStatus.echoes.
  static constexpr std::array<std::string_view, 4> echo_roles{"plant", "observer", "controller", "monitor"};

  /// Who this process is: its role (for the echoes of its own statuses that come back) and its
  /// host's boot id (a peer with the same one shares its clock). Before it, no clock is estimated.
  void identify_as(std::string_view own_role, const BootId& own_boot_id);
  void update(const exo_msgs::ProcessStatus& status, const SampleSource& source = {});
  /// Statuses named `name` count only from the participant of `endpoint` (any of its endpoints'
  /// GUIDs); a stored one from elsewhere is forgotten.
  void trust(const std::string& name, const SampleSource& endpoint);
  /// The state of `name`, if it ever reported.
  [[nodiscard]] std::optional<exo_msgs::ProcessState> state(const std::string& name) const;
  [[nodiscard]] std::optional<exo_msgs::ProcessStatus> latest(const std::string& name) const;
  /// steady_clock time (ns) `name`'s newest accepted status arrived; nullopt if none did.
  [[nodiscard]] std::optional<std::int64_t> last_heard_ns(const std::string& name) const;
  /// `name`'s clock against this process's (clock_offset.h): exactly zero on one host, else the
  /// two-way estimate from the echoes; nullopt before `name` echoed one of this process's statuses.
  [[nodiscard]] std::optional<ClockOffset> clock_offset(const std::string& name) const;
  /// The two-way estimate alone, also where the boot ids say one clock (a check of the exchange:
  /// there the true offset is 0); nullopt before an exchange.
  [[nodiscard]] std::optional<ClockOffset> exchanged_clock_offset(const std::string& name) const;
  /// What this process's next status echoes: the newest status of each echo role, and when it came.
  [[nodiscard]] std::array<exo_msgs::StatusEcho, 4> echoes() const;
  /// Statuses ignored because they named a pinned process from another participant.
  [[nodiscard]] std::uint64_t spoofed() const noexcept { return spoofed_.load(std::memory_order_relaxed); }

  /// Who sent a status of some name: the status writer's GUID and the pid the status carries.
  struct Sender {
    SampleSource source;
    std::int32_t pid = 0;
  };
  /// A sender of a status named `name` other than process `own_pid` (pinned or not), if one ever
  /// came: another process of that name on the domain. The first few distinct senders per name
  /// are kept (max_senders_per_name), so a flood of fake names cannot grow it without bound.
  [[nodiscard]] std::optional<Sender> other_sender(const std::string& name, std::int32_t own_pid) const;
  static constexpr std::size_t max_senders_per_name = 8;
  /// Distinct senders (participant and pid) heard so far, every name together.
  [[nodiscard]] std::size_t sender_count() const;

 private:
  struct Entry {
    exo_msgs::ProcessStatus status;
    SampleSource source;
    std::int64_t heard_ns = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::string, Entry> latest_;
  std::map<std::string, SampleSource> trusted_;
  std::map<std::string, std::vector<Sender>> senders_;
  std::map<std::string, ClockOffsetEstimator> clocks_;
  std::optional<std::size_t> own_role_;  ///< index into echo_roles
  BootId own_boot_id_{};
  std::atomic<std::uint64_t> spoofed_{0};
};

}  // namespace exo
