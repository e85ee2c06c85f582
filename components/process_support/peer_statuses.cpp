#include "process_support/peer_statuses.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "process_support/node_counters.h"

namespace exo {

namespace {
// steady_clock is CLOCK_MONOTONIC (libstdc++), the clock of every status timestamp.
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

void PeerStatuses::update(const exo_msgs::ProcessStatus& status, const SampleSource& source) {
  const auto& raw = status.process_name();
  const std::string name(raw.data(), strnlen(raw.data(), raw.size()));
  std::lock_guard lock(mutex_);
  std::vector<Sender>& senders = senders_[name];
  const bool known = std::any_of(senders.begin(), senders.end(), [&](const Sender& s) {
    return s.pid == status.pid() && s.source.same_participant(source);
  });
  if (!known && senders.size() < max_senders_per_name) senders.push_back(Sender{source, status.pid()});
  if (const auto it = trusted_.find(name); it != trusted_.end() && !it->second.same_participant(source)) {
    saturating_add(spoofed_);
    return;
  }
  const std::int64_t heard_ns = steady_ns();
  latest_[name] = Entry{status, source, heard_ns};
  if (!own_role_) return;
  // This process's status as the peer received it, answered by the peer's status just now.
  const exo_msgs::StatusEcho& echo = status.echoes()[*own_role_];
  if (echo.peer_timestamp_ns() != 0) {
    clocks_[name].add({echo.peer_timestamp_ns(), echo.received_ns(), status.timestamp_ns(), heard_ns});
  }
}

void PeerStatuses::identify_as(std::string_view own_role, const BootId& own_boot_id) {
  std::lock_guard lock(mutex_);
  own_boot_id_ = own_boot_id;
  own_role_.reset();
  for (std::size_t i = 0; i < echo_roles.size(); ++i) {
    if (echo_roles[i] == own_role) own_role_ = i;
  }
}

std::optional<ClockOffset> PeerStatuses::clock_offset(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = latest_.find(name);
  if (it == latest_.end()) return std::nullopt;
  const auto& peer_boot = it->second.status.boot_id();
  const bool known_boot = own_boot_id_ != BootId{};
  if (known_boot && std::equal(peer_boot.begin(), peer_boot.end(), own_boot_id_.begin())) {
    return ClockOffset{0, 0, 0, true};
  }
  const auto clock = clocks_.find(name);
  if (clock == clocks_.end()) return std::nullopt;
  return clock->second.estimate();
}

std::optional<ClockOffset> PeerStatuses::exchanged_clock_offset(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto clock = clocks_.find(name);
  if (clock == clocks_.end()) return std::nullopt;
  return clock->second.estimate();
}

std::array<exo_msgs::StatusEcho, 4> PeerStatuses::echoes() const {
  std::lock_guard lock(mutex_);
  std::array<exo_msgs::StatusEcho, 4> out{};
  for (std::size_t i = 0; i < echo_roles.size(); ++i) {
    const auto it = latest_.find(std::string(echo_roles[i]));
    if (it == latest_.end()) continue;
    out[i].peer_timestamp_ns(it->second.status.timestamp_ns());
    out[i].received_ns(it->second.heard_ns);
  }
  return out;
}

void PeerStatuses::trust(const std::string& name, const SampleSource& endpoint) {
  std::lock_guard lock(mutex_);
  trusted_[name] = endpoint;
  if (const auto it = latest_.find(name); it != latest_.end() && !it->second.source.same_participant(endpoint)) {
    saturating_add(spoofed_);
    latest_.erase(it);
  }
}

std::optional<PeerStatuses::Sender> PeerStatuses::other_sender(const std::string& name, std::int32_t own_pid) const {
  std::lock_guard lock(mutex_);
  const auto it = senders_.find(name);
  if (it == senders_.end()) return std::nullopt;
  for (const Sender& s : it->second) {
    if (s.pid != own_pid) return s;
  }
  return std::nullopt;
}

std::size_t PeerStatuses::sender_count() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [name, senders] : senders_) n += senders.size();
  return n;
}

std::optional<exo_msgs::ProcessState> PeerStatuses::state(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = latest_.find(name);
  if (it == latest_.end()) return std::nullopt;
  return it->second.status.state();
}

std::optional<exo_msgs::ProcessStatus> PeerStatuses::latest(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = latest_.find(name);
  if (it == latest_.end()) return std::nullopt;
  return it->second.status;
}

std::optional<std::int64_t> PeerStatuses::last_heard_ns(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = latest_.find(name);
  if (it == latest_.end()) return std::nullopt;
  return it->second.heard_ns;
}

}  // namespace exo
