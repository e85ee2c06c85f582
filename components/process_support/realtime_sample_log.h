#pragma once
/// The plant's bookkeeping of its samples in real time, from y_k written to the record logged
/// (docs/design.md, "The distributed processes"). A sample is logged, in seq order, once it was
/// judged (tick k+1: was its command there?) and either its command arrived, or a newer command
/// overtook it (the plant drops older ones, so it will never come), or `grace_ticks` passed (then
/// without a command). Allocation-free after construction; the plant's loop thread only.

#include <cstdint>
#include <vector>

#include "exo_msgs/exo.h"

namespace exo {

class RealtimeSampleLog {
 public:
  /// Records a sample can wait for its command: 0.1 s up to 10 kHz.
  static constexpr std::uint64_t max_grace_ticks = 1000;

  /// Throws std::invalid_argument if grace_ticks is 0 or above max_grace_ticks.
  explicit RealtimeSampleLog(std::uint64_t grace_ticks);

  /// The record of sample k, filled by the caller when it writes y_k (truth, publish time).
  exo_msgs::SampleLog& at(std::uint64_t k) noexcept { return slots_[k % slots_.size()]; }

  /// Tick j+1: was the command for j there? With the cumulative counts the record carries.
  void judge(std::uint64_t j, bool on_time, std::uint64_t deadline_misses, std::uint64_t watchdog_trips) noexcept;

  /// A command the plant took at `receive_ns`; y_0 … y_{published_end−1} are out. Returns its
  /// loop round trip in ns, or −1 if its sample was already logged without it (counted late).
  std::int64_t attach(const exo_msgs::TorqueCommand& command, std::int64_t receive_ns,
                      std::uint64_t published_end) noexcept;

  /// At tick `tick`, with the samples below `judged_end` judged: the next record to log, or
  /// nullptr. Call until nullptr.
  const exo_msgs::SampleLog* next_complete(std::uint64_t tick, std::uint64_t judged_end) noexcept;

  /// After a stop: the next answered record below `published_end`, up to the first unanswered
  /// one, or nullptr. The last sample (never judged) is judged by its arrival against `last_due_ns`
  /// (when tick `published_end` was due).
  const exo_msgs::SampleLog* next_answered(std::uint64_t published_end, std::int64_t last_due_ns) noexcept;

  /// Samples logged so far (all below this seq).
  [[nodiscard]] std::uint64_t done() const noexcept { return done_; }
  [[nodiscard]] std::uint64_t never_received() const noexcept { return never_received_; }
  [[nodiscard]] std::uint64_t late() const noexcept { return late_; }

 private:
  std::uint64_t grace_ticks_;
  std::vector<exo_msgs::SampleLog> slots_;
  std::uint64_t done_ = 0;
  bool any_arrival_ = false;
  std::uint64_t newest_arrival_ = 0;
  std::uint64_t never_received_ = 0;
  std::uint64_t late_ = 0;
};

}  // namespace exo
