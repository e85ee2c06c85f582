#pragma once
/// Takes the plant's sample log (SampleLogBatch, in arrival order; the plant writes it in seq
/// order), hands on the records to log in seq order (a record older than one already handed on
/// is counted as a duplicate, never logged out of order). Every record received is handed on,
/// also one the plant logged without its own command (none reached the plant: the controller
/// answered a newer estimate instead, the command was lost, or the controller is down): the torque
/// the device applied at that sample is known and goes to the log. Such records are counted
/// (no_command()), not lost. The samples that will not be logged are those the monitor never got
/// (batches lost on the way: a stopped or slow monitor in real time, or the end of an interrupted
/// run): the not_received gaps. So logged + lost() == the samples of the run.
/// No DDS, no I/O: unit-tested on its own (tests/unit/monitor).

#include <cstdint>
#include <vector>

#include "exo_msgs/exo.h"
#include "missing_commands.h"

namespace exo {

/// A run of consecutive samples the monitor never received (its reason in summary.json: "not_received").
struct LogGap {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;  ///< inclusive
  [[nodiscard]] std::uint64_t size() const noexcept { return last_seq - first_seq + 1; }
};

/// A run of consecutive samples whose command was not there by the next tick: the plant held an
/// older torque (or the safe one) over all of them. A host stall shows as one.
struct TorqueHold {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;  ///< inclusive
  [[nodiscard]] std::uint64_t size() const noexcept { return last_seq - first_seq + 1; }
};

class SampleLogSequencer {
 public:
  /// Holds shorter than `min_hold_samples` are not listed (single misses are routine).
  explicit SampleLogSequencer(std::uint64_t min_hold_samples = 5) : min_hold_(min_hold_samples) {}

  /// Appends to `to_log` the records of `batch` to log now, in seq order (pointers into `batch`),
  /// with or without their own command.
  void add(const exo_msgs::SampleLogBatch& batch, std::vector<const exo_msgs::SampleLog*>& to_log);
  /// End of the run at `end_seq` (exclusive): whatever was not seen below it is a gap.
  void finish(std::uint64_t end_seq);
  /// The holds of at least min_hold_samples seen so far (a sample not received ends a run).
  [[nodiscard]] const std::vector<TorqueHold>& holds() const noexcept { return holds_; }

  [[nodiscard]] std::uint64_t next_seq() const noexcept { return next_seq_; }
  /// Samples not received: the sum of the gaps.
  [[nodiscard]] std::uint64_t lost() const noexcept { return lost_; }
  /// Records handed on that the plant logged without their own command (logged, not lost).
  [[nodiscard]] std::uint64_t no_command() const noexcept { return no_command_; }
  /// Why each of those got no command (those still waiting for a later command: MissingCommands::finish()).
  [[nodiscard]] const MissingCommands& missing_commands() const noexcept { return missing_; }
  [[nodiscard]] const std::vector<LogGap>& gaps() const noexcept { return gaps_; }
  /// Whole batches that never arrived (their samples are in the not_received gaps).
  [[nodiscard]] std::uint64_t batches_lost() const noexcept { return batches_lost_; }
  /// Records that came again or out of order, after their seq was logged or given up.
  [[nodiscard]] std::uint64_t duplicates() const noexcept { return duplicates_; }
  /// The plant's own count of records it could not queue for the log (newest batch's figure).
  [[nodiscard]] std::uint64_t plant_records_dropped() const noexcept { return plant_dropped_; }

 private:
  void add_gap(std::uint64_t first, std::uint64_t last);
  void end_hold();

  std::uint64_t next_seq_ = 0;
  std::uint64_t next_batch_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t no_command_ = 0;
  std::uint64_t batches_lost_ = 0;
  std::uint64_t duplicates_ = 0;
  std::uint64_t plant_dropped_ = 0;
  std::vector<LogGap> gaps_;
  std::uint64_t min_hold_;
  bool in_hold_ = false;
  TorqueHold hold_;
  std::vector<TorqueHold> holds_;
  MissingCommands missing_;
};

}  // namespace exo
