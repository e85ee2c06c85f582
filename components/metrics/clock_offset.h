#pragma once
/// Another process's CLOCK_MONOTONIC against this one's, from the two-way exchange the status
/// heartbeats already make (docs/dds.md, "Clocks across hosts"): every ProcessStatus echoes, per
/// role, the newest status it received from that role (its timestamp and when it arrived), so a
/// process that sees its own status echoed has the four stamps of an NTP exchange. On one host
/// (the same boot id) every process reads the same clock and the offset is exactly zero. No DDS.

#include <array>
#include <cstdint>
#include <optional>

namespace exo {

/// One exchange: t1 this process wrote its status (its clock), t2 the peer received it (peer's
/// clock), t3 the peer wrote the status echoing it (peer's clock), t4 that arrived here (this
/// process's clock).
struct ClockExchange {
  std::int64_t t1_ns = 0;
  std::int64_t t2_ns = 0;
  std::int64_t t3_ns = 0;
  std::int64_t t4_ns = 0;
};

/// peer clock − this clock. The true offset lies within offset ± uncertainty whatever the
/// asymmetry of the two directions (uncertainty = half the exchange's network round trip), up to
/// the clocks' drift over the peer's hold (t3 − t2, at most the 1 s heartbeat).
struct ClockOffset {
  std::int64_t offset_ns = 0;
  std::int64_t uncertainty_ns = 0;
  std::uint64_t exchanges = 0;  ///< exchanges used so far (0: the same clock, exact)
  bool same_clock = false;      ///< one host: offset and uncertainty are exactly zero
};

/// Keeps the last `window` exchanges and answers with the one of the shortest round trip (the
/// tightest bound), as NTP's clock filter does.
class ClockOffsetEstimator {
 public:
  static constexpr std::size_t window = 8;

  /// False, and ignored, where the stamps are not causal (a round trip below zero, or unset).
  bool add(const ClockExchange& x) noexcept {
    if (x.t1_ns <= 0 || x.t2_ns <= 0 || x.t3_ns < x.t2_ns || x.t4_ns < x.t1_ns) return false;
    const std::int64_t round_trip = (x.t4_ns - x.t1_ns) - (x.t3_ns - x.t2_ns);
    if (round_trip < 0) return false;
    // The same status echoed again (no newer one arrived at the peer) is the same exchange.
    if (count_ > 0 && last_.t1_ns == x.t1_ns && last_.t3_ns == x.t3_ns) return false;
    last_ = x;
    Sample& s = samples_[next_];
    s.offset_ns = ((x.t2_ns - x.t1_ns) + (x.t3_ns - x.t4_ns)) / 2;
    s.round_trip_ns = round_trip;
    next_ = (next_ + 1) % window;
    ++count_;
    return true;
  }

  [[nodiscard]] std::optional<ClockOffset> estimate() const noexcept {
    if (count_ == 0) return std::nullopt;
    const std::size_t n = count_ < window ? static_cast<std::size_t>(count_) : window;
    const Sample* best = &samples_[0];
    for (std::size_t i = 1; i < n; ++i) {
      if (samples_[i].round_trip_ns < best->round_trip_ns) best = &samples_[i];
    }
    return ClockOffset{best->offset_ns, (best->round_trip_ns + 1) / 2, count_, false};
  }

 private:
  struct Sample {
    std::int64_t offset_ns = 0;
    std::int64_t round_trip_ns = 0;
  };
  std::array<Sample, window> samples_{};
  std::size_t next_ = 0;
  std::uint64_t count_ = 0;
  ClockExchange last_{};
};

}  // namespace exo
