#pragma once
/// Why a sample the plant logged without its own command got none: where the chain
/// plant -> observer -> controller -> plant broke for it. Read from the masks the observer and the
/// controller put in every output (inputs_seen_mask, outputs_published_mask: bit i is the seq
/// 1 + i before the output's), which the plant logs with the next command it takes. A sample is
/// judged by the first later record with a command within 64 samples; without one (the chain
/// stopped: a dead or stopped process, a link down, the run's end) it stays undetermined
/// (docs/dds.md, "Why a sample has no command"). No DDS, no I/O.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "exo_msgs/exo.h"

namespace exo {

enum class MissingCommandReason : std::uint8_t {
  command_not_taken,         ///< the controller sent it; the plant did not take it in time (lost, overtaken, refused)
  estimate_not_answered,     ///< the estimate reached the controller, which did not answer it (older than its newest, refused)
  estimate_not_received,     ///< the observer sent the estimate; the controller never read it (lost, or replaced by a newer one in its reader)
  measurement_not_answered,  ///< y_k reached the observer, which did not answer it
  measurement_not_received,  ///< y_k never reached the observer (lost, or replaced by a newer one in its reader)
  undetermined,              ///< no command came within 64 samples after it to tell
};
inline constexpr std::size_t missing_command_reason_count = 6;

[[nodiscard]] std::string_view to_string(MissingCommandReason reason) noexcept;

/// Consecutive samples without a command, for one reason.
struct MissingCommandRun {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;  ///< inclusive
  MissingCommandReason reason = MissingCommandReason::undetermined;
};

/// After construction record() allocates nothing: the samples waiting for a later command are at
/// most 65 (a fixed ring) and the runs are listed up to max_runs (the rest only counted).
class MissingCommands {
 public:
  static constexpr std::size_t max_runs = 1000;
  MissingCommands() { runs_.reserve(max_runs); }

  /// Every record the monitor logs, in seq order.
  void record(const exo_msgs::SampleLog& r);
  /// End of the log: what is still waiting for a later command is undetermined.
  void finish();

  [[nodiscard]] std::uint64_t count(MissingCommandReason reason) const noexcept {
    return counts_[static_cast<std::size_t>(reason)];
  }
  /// The first max_runs runs, in seq order (a run ends at a change of reason or a seq not
  /// consecutive); runs_not_listed() counts those after.
  [[nodiscard]] const std::vector<MissingCommandRun>& runs() const noexcept { return runs_; }
  [[nodiscard]] std::uint64_t runs_not_listed() const noexcept { return runs_not_listed_; }

 private:
  void settle(std::uint64_t seq, MissingCommandReason reason);
  void settle_oldest(MissingCommandReason reason);

  // The seqs without a command not judged yet, oldest first: all within the 64 before the newest
  // record (older ones are settled on arrival of a newer record), so 64 slots and the newest hold them.
  std::array<std::uint64_t, 65> waiting_{};
  std::size_t waiting_first_ = 0;
  std::size_t waiting_count_ = 0;
  std::uint64_t runs_not_listed_ = 0;
  bool last_run_listed_ = true;
  std::array<std::uint64_t, missing_command_reason_count> counts_{};
  std::vector<MissingCommandRun> runs_;
  std::optional<MissingCommandRun> last_run_;  ///< the run being extended, listed or not
};

}  // namespace exo
