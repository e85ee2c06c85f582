#pragma once
/// Seeded Gaussian noise with its own generator (xoshiro256** + Box–Muller), so that a seed gives
/// the same sequence on every platform and standard library: the in-process simulator and the
/// distributed plant must draw identical noise.

#include <array>
#include <cstdint>

namespace exo {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) noexcept;
  /// A standard normal draw (mean 0, variance 1).
  double next() noexcept;

 private:
  std::uint64_t next_u64() noexcept;
  double next_uniform_open() noexcept;  ///< in (0, 1)

  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace exo
