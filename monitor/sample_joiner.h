#pragma once
/// Joins the three samples that make one SampleRecord (truth, estimate, command of the same seq)
/// and hands complete records out in seq order. A seq that stays incomplete while newer ones are
/// complete `give_up_after` samples later is declared lost (a gap), so one missing sample never
/// stalls the log. Runs on the monitor's own thread, never the control path's.

#include <cstdint>
#include <optional>
#include <vector>

#include "exo_msgs/exo.h"

namespace exo {

struct JoinedSample {
  exo_msgs::PlantTruth truth;
  exo_msgs::StateEstimate estimate;
  exo_msgs::TorqueCommand command;
};

struct Gap {
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;  ///< inclusive
};

class SampleJoiner {
 public:
  SampleJoiner(std::size_t capacity, std::uint64_t give_up_after);

  void add(const exo_msgs::PlantTruth& t);
  void add(const exo_msgs::StateEstimate& e);
  void add(const exo_msgs::TorqueCommand& c);

  /// The next record in order, if complete (or after skipping a lost run of seqs).
  std::optional<JoinedSample> next();
  /// Gives up on everything still missing below `end_seq` (end of run): the rest are gaps.
  void finish(std::uint64_t end_seq);

  [[nodiscard]] std::uint64_t next_seq() const noexcept { return next_seq_; }
  [[nodiscard]] std::uint64_t lost() const noexcept { return lost_; }
  [[nodiscard]] const std::vector<Gap>& gaps() const noexcept { return gaps_; }
  /// Samples that arrived for a seq already emitted or given up (late or duplicated).
  [[nodiscard]] std::uint64_t dropped_too_old() const noexcept { return too_old_; }
  /// Samples dropped because they were a whole ring ahead of the oldest pending seq.
  [[nodiscard]] std::uint64_t dropped_overflow() const noexcept { return overflowed_; }

 private:
  struct Slot {
    std::uint64_t seq = ~std::uint64_t{0};
    unsigned parts = 0;  ///< bit 0 truth, 1 estimate, 2 command
    JoinedSample sample;
  };
  Slot* slot_for(std::uint64_t seq);

  std::vector<Slot> slots_;
  std::uint64_t give_up_after_;
  std::uint64_t next_seq_ = 0;
  std::uint64_t newest_complete_ = 0;
  bool any_complete_ = false;
  std::uint64_t lost_ = 0;
  std::uint64_t too_old_ = 0;
  std::uint64_t overflowed_ = 0;
  std::vector<Gap> gaps_;
};

}  // namespace exo
