#pragma once
/// The in-memory implementation of transport.h, for unit tests of the process cores: an Outbox
/// that keeps what was written (or hands it on at once, as a listener would), optionally
/// refusing writes; and a PeerDirectory whose peers' statuses the test sets.

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "process_support/peer_statuses.h"
#include "process_support/transport.h"

namespace exo {

template <class T>
class InMemoryOutbox final : public Outbox<T> {
 public:
  /// Called with every accepted sample, synchronously (like a DDS listener on the same thread).
  std::function<void(const T&)> deliver;
  /// While true, write() refuses (returns false and keeps nothing).
  bool refuse = false;
  std::vector<T> written;
  std::size_t refused = 0;

  bool write(const T& sample) noexcept override {
    if (refuse) {
      ++refused;
      return false;
    }
    written.push_back(sample);
    if (deliver) deliver(sample);
    return true;
  }
};

class InMemoryPeers final : public PeerDirectory {
 public:
  std::vector<exo_msgs::ProcessState> reported;  ///< every state this process reported, in order

  void report_state(exo_msgs::ProcessState state) override { reported.push_back(state); }
  [[nodiscard]] std::optional<exo_msgs::ProcessStatus> latest(std::string_view name) const override {
    return statuses_.latest(std::string(name));
  }
  [[nodiscard]] std::optional<std::int64_t> last_heard_ns(std::string_view name) const override {
    return statuses_.last_heard_ns(std::string(name));
  }
  [[nodiscard]] std::uint64_t spoofed_statuses() const override { return statuses_.spoofed(); }
  /// The offset set_clock_offset() gave `name`, else what the statuses' echoes give.
  [[nodiscard]] std::optional<ClockOffset> clock_offset(std::string_view name) const override {
    if (const auto it = offsets_.find(std::string(name)); it != offsets_.end()) return it->second;
    return statuses_.clock_offset(std::string(name));
  }
  void set_clock_offset(const std::string& name, const ClockOffset& offset) { offsets_[name] = offset; }
  [[nodiscard]] std::optional<ClockOffset> exchanged_clock_offset(std::string_view name) const override {
    return statuses_.exchanged_clock_offset(std::string(name));
  }

  /// Sets the status of peer `name` (its process_name is filled in), from no particular sender.
  void set(const std::string& name, exo_msgs::ProcessStatus status, const SampleSource& source = {}) {
    std::array<char, 32> raw{};
    std::memcpy(raw.data(), name.data(), std::min<std::size_t>(name.size(), 31));
    status.process_name(raw);
    statuses_.update(status, source);
  }
  void set_state(const std::string& name, exo_msgs::ProcessState state, const SampleSource& source = {}) {
    exo_msgs::ProcessStatus s = statuses_.latest(name).value_or(exo_msgs::ProcessStatus{});
    s.state(state);
    set(name, s, source);
  }
  /// The statuses as a process keeps them (pinning by trust(), spoofed ones counted).
  [[nodiscard]] PeerStatuses& statuses() noexcept { return statuses_; }

 private:
  PeerStatuses statuses_;
  std::map<std::string, ClockOffset> offsets_;
};

}  // namespace exo
