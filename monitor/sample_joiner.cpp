#include "sample_joiner.h"

namespace exo {

namespace {
constexpr unsigned all_parts = 0b111;
}

SampleJoiner::SampleJoiner(std::size_t capacity, std::uint64_t give_up_after)
    : slots_(capacity), give_up_after_(give_up_after) {}

SampleJoiner::Slot* SampleJoiner::slot_for(std::uint64_t seq) {
  if (seq < next_seq_) {
    ++too_old_;
    return nullptr;
  }
  if (seq >= next_seq_ + slots_.size()) {  // the joiner fell a whole ring behind: drop, never stall
    ++overflowed_;
    return nullptr;
  }
  Slot& s = slots_[seq % slots_.size()];
  if (s.seq != seq) {
    s.seq = seq;
    s.parts = 0;
  }
  return &s;
}

void SampleJoiner::add(const exo_msgs::PlantTruth& t) {
  if (Slot* s = slot_for(t.seq())) {
    s->sample.truth = t;
    s->parts |= 1U;
    if (s->parts == all_parts && (!any_complete_ || t.seq() > newest_complete_)) newest_complete_ = t.seq(), any_complete_ = true;
  }
}

void SampleJoiner::add(const exo_msgs::StateEstimate& e) {
  if (Slot* s = slot_for(e.seq())) {
    s->sample.estimate = e;
    s->parts |= 2U;
    if (s->parts == all_parts && (!any_complete_ || e.seq() > newest_complete_)) newest_complete_ = e.seq(), any_complete_ = true;
  }
}

void SampleJoiner::add(const exo_msgs::TorqueCommand& c) {
  if (Slot* s = slot_for(c.seq())) {
    s->sample.command = c;
    s->parts |= 4U;
    if (s->parts == all_parts && (!any_complete_ || c.seq() > newest_complete_)) newest_complete_ = c.seq(), any_complete_ = true;
  }
}

std::optional<JoinedSample> SampleJoiner::next() {
  for (;;) {
    Slot& s = slots_[next_seq_ % slots_.size()];
    if (s.seq == next_seq_ && s.parts == all_parts) {
      s.parts = 0;
      ++next_seq_;
      return s.sample;
    }
    if (!any_complete_ || newest_complete_ < next_seq_ + give_up_after_) return std::nullopt;
    // Declare the missing run lost: up to the next complete record.
    std::uint64_t k = next_seq_;
    while (k < newest_complete_) {
      const Slot& c = slots_[k % slots_.size()];
      if (c.seq == k && c.parts == all_parts) break;
      ++k;
    }
    const std::uint64_t first = next_seq_;
    lost_ += k - first;
    if (k > first) gaps_.push_back({first, k - 1});
    next_seq_ = k;
  }
}

void SampleJoiner::finish(std::uint64_t end_seq) {
  // Emit what is complete first (the caller drains next()), then call this: the rest is lost.
  if (end_seq > next_seq_) {
    const std::uint64_t first = next_seq_;
    lost_ += end_seq - first;
    gaps_.push_back({first, end_seq - 1});
    next_seq_ = end_seq;
  }
}

}  // namespace exo
