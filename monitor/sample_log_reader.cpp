#include "sample_log_reader.h"

#include <algorithm>

namespace exo {

std::string_view to_string(GapReason reason) noexcept {
  return reason == GapReason::no_command ? "no_command" : "not_received";
}

void SampleLogSequencer::add_gap(std::uint64_t first, std::uint64_t last, GapReason reason) {
  lost_ += last - first + 1;
  if (!gaps_.empty() && gaps_.back().reason == reason && gaps_.back().last_seq + 1 == first) {
    gaps_.back().last_seq = last;  // one gap per contiguous run of one reason
    return;
  }
  gaps_.push_back({first, last, reason});
}

std::uint64_t SampleLogSequencer::lost(GapReason reason) const noexcept {
  std::uint64_t total = 0;
  for (const auto& g : gaps_)
    if (g.reason == reason) total += g.size();
  return total;
}

void SampleLogSequencer::end_hold() {
  if (in_hold_ && hold_.size() >= min_hold_) holds_.push_back(hold_);
  in_hold_ = false;
}

void SampleLogSequencer::add(const exo_msgs::SampleLogBatch& batch, std::vector<const exo_msgs::SampleLog*>& to_log) {
  if (batch.batch_index() < next_batch_) {
    duplicates_ += batch.samples().size();
    return;
  }
  batches_lost_ += batch.batch_index() - next_batch_;
  next_batch_ = batch.batch_index() + 1;
  plant_dropped_ = std::max(plant_dropped_, batch.records_dropped());
  for (const auto& r : batch.samples()) {
    const std::uint64_t seq = r.truth().seq();
    if (seq < next_seq_) {
      ++duplicates_;
      continue;
    }
    if (seq > next_seq_) {
      add_gap(next_seq_, seq - 1, GapReason::not_received);
      end_hold();
    }
    next_seq_ = seq + 1;
    if (r.command_on_time()) {
      end_hold();
    } else if (in_hold_) {
      hold_.last_seq = seq;
    } else {
      in_hold_ = true;
      hold_ = {seq, seq};
    }
    if (r.command_received()) {
      to_log.push_back(&r);
    } else {
      add_gap(seq, seq, GapReason::no_command);
    }
  }
}

void SampleLogSequencer::finish(std::uint64_t end_seq) {
  end_hold();
  if (end_seq > next_seq_) {
    add_gap(next_seq_, end_seq - 1, GapReason::not_received);
    next_seq_ = end_seq;
  }
}

}  // namespace exo
