#pragma once
/// A fixed-size latency histogram: the percentiles of an unbounded stream of latencies in constant
/// memory (22.5 KB, whatever the run's length), for the monitor's hops and the plant's round trip.
///
/// Buckets (values in ns, q = value / 1000 rounded down, i.e. whole µs):
///   - q < 1024 µs: one bucket per µs (1024 linear buckets);
///   - 1024 µs ≤ q < 2^24 µs (16.8 s): 128 buckets per power of two, so a bucket [lo, hi) is at
///     most lo/128 wide (14 octaves, 1792 buckets);
///   - larger values are counted in overflow().
/// Accuracy of summary(): count, max and mean are exact (mean: an exact integer sum divided once);
/// each percentile (nearest rank, as summarize_latencies_ns) is reported as the centre of the bucket
/// holding that rank, clamped to the exact [min, max], so it differs from the exact nearest-rank
/// value by at most half that bucket's width: ≤ 0.5 µs below 1.024 ms, ≤ 1/256 (0.39 %) of the
/// value above. A percentile whose rank falls in the overflow is reported as the exact maximum.
/// add() is noexcept and allocates nothing (the buckets are allocated by the constructor), so it
/// may sit on a real-time path.

#include <cstdint>
#include <vector>

#include "metrics/latency_summary.h"

namespace exo {

class LatencyHistogram {
 public:
  static constexpr std::uint64_t linear_buckets = 1024;   ///< 1 µs each, up to 1.024 ms
  static constexpr int sub_bucket_bits = 7;                ///< 2^7 = 128 buckets per octave above
  static constexpr int first_octave = 10;                  ///< 2^10 µs = 1.024 ms
  static constexpr int octaves = 14;                       ///< up to 2^24 µs = 16.8 s
  static constexpr std::uint64_t bucket_count = linear_buckets + (std::uint64_t{octaves} << sub_bucket_bits);
  static constexpr std::int64_t range_end_ns = (std::int64_t{1} << (first_octave + octaves)) * 1000;

  LatencyHistogram();

  /// Counts one latency; a negative value means unknown and is counted in unknown() only.
  void add(std::int64_t value_ns) noexcept;
  /// Forgets every value (the buckets stay allocated).
  void reset() noexcept;

  /// Percentiles, max and mean of the values ≥ 0, with the accuracy stated above.
  [[nodiscard]] LatencySummary summary() const noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t unknown() const noexcept { return unknown_; }
  [[nodiscard]] std::uint64_t overflow() const noexcept { return overflow_; }
  [[nodiscard]] std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  /// The values counted in one bucket (< bucket_count), for drawing the histogram.
  [[nodiscard]] std::uint64_t bucket_value_count(std::uint64_t bucket) const noexcept { return counts_[bucket]; }

  /// The bucket a value ≥ 0 below range_end_ns falls in, and that bucket's bounds [lower, upper) in ns.
  [[nodiscard]] static std::uint64_t bucket_of(std::int64_t value_ns) noexcept;
  [[nodiscard]] static std::int64_t bucket_lower_ns(std::uint64_t bucket) noexcept;
  [[nodiscard]] static std::int64_t bucket_upper_ns(std::uint64_t bucket) noexcept;

 private:
  /// The value reported for the nearest-rank percentile q (0 < q ≤ 1), ns.
  [[nodiscard]] double percentile_ns(double q) const noexcept;

  std::vector<std::uint64_t> counts_;
  std::uint64_t count_ = 0;
  std::uint64_t unknown_ = 0;
  std::uint64_t overflow_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  // Exact sum of every value ≥ 0 (3.6e8 samples of up to 9.2e18 ns need more than 64 bits).
  __extension__ unsigned __int128 sum_ns_ = 0;
};

}  // namespace exo
