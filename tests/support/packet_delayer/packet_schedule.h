#pragma once
/// The pure part of exo-packet-delayer (tests/support/packet_delayer): for each packet taken from
/// the queue, drop it (with a fixed probability, from a seeded generator, so a run is
/// reproducible) or release it a fixed delay after it arrived, never before a packet that came
/// earlier (order is kept: a packet's release is at least the previous one's). No netfilter, no
/// clock: the caller passes the arrival times, so a test drives it with made-up ones.

#include <algorithm>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::netfault {

struct ScheduleSettings {
  std::int64_t delay_ns = 0;      ///< every packet kept is released this long after it arrived (or later: order)
  double drop_probability = 0.0;  ///< 0..1, each packet independently
  std::uint64_t seed = 1;
};

/// What to do with one packet.
struct PacketDecision {
  bool drop = false;
  std::int64_t release_ns = 0;  ///< when to let it go (kept packets only)
};

class PacketSchedule {
 public:
  /// Throws std::invalid_argument naming the setting out of range.
  explicit PacketSchedule(const ScheduleSettings& settings) : settings_(settings), random_(settings.seed) {
    if (settings.delay_ns < 0) throw std::invalid_argument("delay must be >= 0, got " + std::to_string(settings.delay_ns) + " ns");
    if (!(settings.drop_probability >= 0.0 && settings.drop_probability <= 1.0)) {
      throw std::invalid_argument("drop probability must be within 0..1, got " + std::to_string(settings.drop_probability));
    }
  }

  /// The packet that arrived at `arrival_ns` (non-decreasing from one call to the next).
  PacketDecision on_packet(std::int64_t arrival_ns) noexcept {
    // 53 random bits as a double in [0, 1): the same sequence on every platform for a seed
    // (std::uniform_real_distribution's algorithm is the library's own).
    const double u = static_cast<double>(random_() >> 11) * 0x1.0p-53;
    if (u < settings_.drop_probability) return {true, 0};
    last_release_ns_ = std::max(arrival_ns + settings_.delay_ns, last_release_ns_);
    return {false, last_release_ns_};
  }

 private:
  ScheduleSettings settings_;
  std::mt19937_64 random_;
  std::int64_t last_release_ns_ = 0;
};

/// The delays achieved (release - arrival), for the counters at exit.
class DelayStats {
 public:
  void add(std::int64_t delay_ns) { delays_.push_back(delay_ns); }
  [[nodiscard]] std::size_t count() const noexcept { return delays_.size(); }
  /// The q-quantile (0..1, nearest rank) of the delays; 0 with none.
  [[nodiscard]] std::int64_t quantile(double q) const {
    if (delays_.empty()) return 0;
    std::vector<std::int64_t> sorted = delays_;
    const auto rank = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank), sorted.end());
    return sorted[rank];
  }
  [[nodiscard]] std::int64_t max() const noexcept {
    return delays_.empty() ? 0 : *std::max_element(delays_.begin(), delays_.end());
  }

 private:
  std::vector<std::int64_t> delays_;
};

}  // namespace exo::netfault
