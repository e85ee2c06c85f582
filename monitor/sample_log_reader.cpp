#include "sample_log_reader.h"

#include <algorithm>

namespace exo {

void SampleLogSequencer::add_gap(std::uint64_t first, std::uint64_t last) {
  lost_ += last - first + 1;
  if (!gaps_.empty() && gaps_.back().last_seq + 1 == first) {
    gaps_.back().last_seq = last;  // one gap per contiguous run
    return;
  }
  gaps_.push_back({first, last});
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
      add_gap(next_seq_, seq - 1);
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
    if (!r.command_received()) ++no_command_;
    missing_.record(r);
    to_log.push_back(&r);
  }
}

void SampleLogSequencer::finish(std::uint64_t end_seq) {
  end_hold();
  missing_.finish();
  if (end_seq > next_seq_) {
    add_gap(next_seq_, end_seq - 1);
    next_seq_ = end_seq;
  }
}

}  // namespace exo
