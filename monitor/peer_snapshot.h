#pragma once
/// The peers' newest statuses frozen at one moment: what the run's summary is built from. The
/// live monitor takes it once the run is over (so a status arriving meanwhile cannot make the
/// summary differ from what run.mcap records), replay rebuilds it from the recording.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "exo_msgs/exo.h"
#include "process_support/transport.h"

namespace exo {

class PeerSnapshot final : public PeerDirectory {
 public:
  /// The roles a snapshot holds, in this order (the summary reads the first three).
  static constexpr std::array<std::string_view, 4> roles{"plant", "observer", "controller", "monitor"};

  PeerSnapshot() = default;
  /// The newest status of each role in `peers` and its spoofed count, as they stand.
  static PeerSnapshot of(const PeerDirectory& peers) {
    PeerSnapshot s;
    for (std::size_t i = 0; i < roles.size(); ++i) s.statuses_[i] = peers.latest(roles[i]);
    s.spoofed_ = peers.spoofed_statuses();
    return s;
  }
  /// Sets `role`'s status; false if it is not one of roles.
  bool set(std::string_view role, const exo_msgs::ProcessStatus& status) {
    for (std::size_t i = 0; i < roles.size(); ++i) {
      if (roles[i] == role) {
        statuses_[i] = status;
        return true;
      }
    }
    return false;
  }
  void set_spoofed(std::uint64_t count) noexcept { spoofed_ = count; }

  void report_state(exo_msgs::ProcessState) override {}
  [[nodiscard]] std::optional<exo_msgs::ProcessStatus> latest(std::string_view name) const override {
    for (std::size_t i = 0; i < roles.size(); ++i) {
      if (roles[i] == name) return statuses_[i];
    }
    return std::nullopt;
  }
  [[nodiscard]] std::optional<std::int64_t> last_heard_ns(std::string_view) const override { return std::nullopt; }
  [[nodiscard]] std::uint64_t spoofed_statuses() const override { return spoofed_; }
  [[nodiscard]] std::optional<ClockOffset> clock_offset(std::string_view) const override { return std::nullopt; }
  [[nodiscard]] std::optional<ClockOffset> exchanged_clock_offset(std::string_view) const override {
    return std::nullopt;
  }

 private:
  std::array<std::optional<exo_msgs::ProcessStatus>, roles.size()> statuses_{};
  std::uint64_t spoofed_ = 0;
};

}  // namespace exo
