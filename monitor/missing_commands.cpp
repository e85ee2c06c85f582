#include "missing_commands.h"

namespace exo {

std::string_view to_string(MissingCommandReason reason) noexcept {
  switch (reason) {
    case MissingCommandReason::command_not_taken: return "command_not_taken";
    case MissingCommandReason::estimate_not_answered: return "estimate_not_answered";
    case MissingCommandReason::estimate_not_received: return "estimate_not_received";
    case MissingCommandReason::measurement_not_answered: return "measurement_not_answered";
    case MissingCommandReason::measurement_not_received: return "measurement_not_received";
    case MissingCommandReason::undetermined: return "undetermined";
  }
  return "undetermined";
}

void MissingCommands::settle(std::uint64_t seq, MissingCommandReason reason) {
  ++counts_[static_cast<std::size_t>(reason)];
  if (last_run_ && last_run_->reason == reason && last_run_->last_seq + 1 == seq) {
    last_run_->last_seq = seq;
    if (last_run_listed_) runs_.back().last_seq = seq;
    return;
  }
  last_run_ = MissingCommandRun{seq, seq, reason};
  last_run_listed_ = runs_.size() < max_runs;
  if (last_run_listed_) {
    runs_.push_back(*last_run_);
  } else {
    ++runs_not_listed_;
  }
}

void MissingCommands::settle_oldest(MissingCommandReason reason) {
  settle(waiting_[waiting_first_], reason);
  waiting_first_ = (waiting_first_ + 1) % waiting_.size();
  --waiting_count_;
}

void MissingCommands::record(const exo_msgs::SampleLog& r) {
  const std::uint64_t seq = r.truth().seq();
  // Beyond the masks' reach of this and every later command: settled now.
  while (waiting_count_ > 0 && waiting_[waiting_first_] + 64 < seq) settle_oldest(MissingCommandReason::undetermined);
  if (!r.command_received()) {
    // Every waiting seq is within the 64 before this one, so the ring has room.
    waiting_[(waiting_first_ + waiting_count_) % waiting_.size()] = seq;
    ++waiting_count_;
    return;
  }
  // Command seq answers this sample: its masks (and its estimate's) cover seq − 64 .. seq − 1.
  const exo_msgs::TorqueCommand& c = r.command();
  const exo_msgs::StateEstimate& e = c.estimate();
  const auto has = [](std::uint64_t mask, std::uint64_t bit) { return ((mask >> bit) & 1U) != 0; };
  while (waiting_count_ > 0) {
    const std::uint64_t back = seq - 1 - waiting_[waiting_first_];  // < 64: older ones were settled above
    MissingCommandReason reason = MissingCommandReason::measurement_not_received;
    if (has(c.outputs_published_mask(), back)) {
      reason = MissingCommandReason::command_not_taken;
    } else if (has(c.inputs_seen_mask(), back)) {
      reason = MissingCommandReason::estimate_not_answered;
    } else if (has(e.outputs_published_mask(), back)) {
      reason = MissingCommandReason::estimate_not_received;
    } else if (has(e.inputs_seen_mask(), back)) {
      reason = MissingCommandReason::measurement_not_answered;
    }
    settle_oldest(reason);
  }
}

void MissingCommands::finish() {
  while (waiting_count_ > 0) settle_oldest(MissingCommandReason::undetermined);
}

}  // namespace exo
