#include "process_support/realtime_sample_log.h"

#include <stdexcept>
#include <string>

namespace exo {

RealtimeSampleLog::RealtimeSampleLog(std::uint64_t grace_ticks) : grace_ticks_(grace_ticks) {
  if (grace_ticks == 0 || grace_ticks > max_grace_ticks) {
    throw std::invalid_argument("RealtimeSampleLog: grace_ticks must be in 1.." + std::to_string(max_grace_ticks) +
                                ", got " + std::to_string(grace_ticks));
  }
  slots_.resize(max_grace_ticks + 24);  // > grace + the ticks between judging and logging
}

void RealtimeSampleLog::judge(std::uint64_t j, bool on_time, std::uint64_t deadline_misses,
                              std::uint64_t watchdog_trips) noexcept {
  exo_msgs::SampleLog& r = at(j);
  r.command_on_time(on_time);
  r.deadline_misses(deadline_misses);
  r.watchdog_trips(watchdog_trips);
}

std::int64_t RealtimeSampleLog::attach(const exo_msgs::TorqueCommand& command, std::int64_t receive_ns,
                                       std::uint64_t published_end) noexcept {
  const std::uint64_t j = command.seq();
  any_arrival_ = true;
  newest_arrival_ = j;
  if (j < done_ || j >= published_end) {
    ++late_;  // its sample was already logged without it (or a seq from nowhere)
    return -1;
  }
  exo_msgs::SampleLog& r = at(j);
  r.command(command);
  r.command_receive_ns(receive_ns);
  r.loop_round_trip_ns(receive_ns - r.plant_publish_ns());
  r.command_received(true);
  return r.loop_round_trip_ns();
}

const exo_msgs::SampleLog* RealtimeSampleLog::next_complete(std::uint64_t tick, std::uint64_t judged_end) noexcept {
  if (done_ >= judged_end) return nullptr;
  const exo_msgs::SampleLog& r = at(done_);
  const bool overtaken = any_arrival_ && newest_arrival_ >= done_;
  if (!r.command_received() && !overtaken && tick - done_ < grace_ticks_) return nullptr;
  if (!r.command_received()) ++never_received_;
  ++done_;
  return &r;
}

const exo_msgs::SampleLog* RealtimeSampleLog::next_answered(std::uint64_t published_end,
                                                            std::int64_t last_due_ns) noexcept {
  if (done_ >= published_end || !at(done_).command_received()) return nullptr;
  exo_msgs::SampleLog& r = at(done_);
  if (done_ + 1 == published_end) r.command_on_time(r.command_receive_ns() <= last_due_ns);
  ++done_;
  return &r;
}

}  // namespace exo
