#include "plant_simulation/gaussian_noise.h"

#include <cmath>
#include <numbers>

namespace exo {
namespace {

// splitmix64 (Steele, Lea, Flood 2014): expands one 64-bit seed into a well-mixed xoshiro state,
// never all zero.
std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

constexpr std::uint64_t rotl(std::uint64_t v, int k) noexcept { return (v << k) | (v >> (64 - k)); }

}  // namespace

GaussianNoise::GaussianNoise(std::uint64_t seed) noexcept {
  std::uint64_t x = seed;
  for (std::uint64_t& word : s_) word = splitmix64(x);
}

// xoshiro256** (Blackman, Vigna 2018).
std::uint64_t GaussianNoise::next_u64() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5U, 7) * 9U;
  const std::uint64_t t = s_[1] << 17U;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double GaussianNoise::next_uniform_open() noexcept {
  // The top 53 bits on the grid (j + 1/2)·2⁻⁵³: strictly inside (0, 1), so log() below is finite.
  return (static_cast<double>(next_u64() >> 11U) + 0.5) * 0x1.0p-53;
}

double GaussianNoise::next() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box–Muller: two uniforms give two independent standard normals; the second is kept.
  const double u1 = next_uniform_open();
  const double u2 = next_uniform_open();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace exo
