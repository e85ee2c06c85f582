// GaussianNoise: the seeded xoshiro256** + Box–Muller generator shared by every run mode.

#include "plant_simulation/gaussian_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace exo {
namespace {

TEST(GaussianNoiseTest, MatchesIndependentlyComputedSequence) {
  // From an exact-integer Python port of splitmix64 → xoshiro256** → (j + ½)·2⁻⁵³ → Box–Muller
  // (cos first, then sin); 1e-15 absorbs a 1-ulp difference between libm implementations.
  struct Golden {
    std::uint64_t seed;
    double draws[4];
  };
  const Golden goldens[] = {
      {0, {-0.01410679738124918, -1.0085864725210538, -1.8458950876958276, 1.0669282078900464}},
      {1, {-0.8327414344656706, -0.10752148995724783, -0.8173209811151118, 0.66473296917503}},
      {42, {-1.6132237513849164, 1.5344873235334187, 0.7816920450573488, -0.4001934943234848}},
  };
  for (const Golden& golden : goldens) {
    GaussianNoise noise(golden.seed);
    for (double expected : golden.draws) EXPECT_NEAR(noise.next(), expected, 1e-15) << "seed " << golden.seed;
  }
}

TEST(GaussianNoiseTest, SameSeedGivesSameSequence) {
  GaussianNoise a(12345), b(12345);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next(), b.next()) << i;
}

TEST(GaussianNoiseTest, DifferentSeedsGiveDifferentSequences) {
  GaussianNoise a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.next() == b.next() ? 1 : 0;
  // Independent continuous draws coincide with probability ~2⁻⁵³ each.
  EXPECT_EQ(equal, 0);
}

TEST(GaussianNoiseTest, DrawsAreStandardNormal) {
  constexpr int n = 1'000'000;
  GaussianNoise noise(2025);
  double sum = 0.0, sum_sq = 0.0, sum_cross = 0.0;
  int beyond_two_sigma = 0;
  double previous = noise.next();
  for (int i = 0; i < n; ++i) {
    const double z = noise.next();
    sum += z;
    sum_sq += z * z;
    sum_cross += z * previous;
    beyond_two_sigma += std::abs(z) > 2.0 ? 1 : 0;
    previous = z;
  }
  const double mean = sum / n;
  const double variance = (sum_sq - n * mean * mean) / (n - 1);
  const double lag_one_correlation = sum_cross / n;
  const double tail_fraction = static_cast<double>(beyond_two_sigma) / n;
  // Five standard errors for each statistic of n i.i.d. N(0, 1) draws (false alarm ~6e-7):
  // mean 1/√n; variance: (n−1)s² ~ χ²(n−1), so s² has sd √(2/(n−1)); lag-1 product 1/√n;
  // P(|z| > 2) = 0.0455 with binomial sd √(p(1−p)/n).
  const double n_root = std::sqrt(static_cast<double>(n));
  EXPECT_LT(std::abs(mean), 5.0 / n_root);
  EXPECT_LT(std::abs(variance - 1.0), 5.0 * std::sqrt(2.0 / (n - 1)));
  EXPECT_LT(std::abs(lag_one_correlation), 5.0 / n_root);
  const double p_tail = 0.04550026389635842;  // 2·(1 − Φ(2))
  EXPECT_LT(std::abs(tail_fraction - p_tail), 5.0 * std::sqrt(p_tail * (1.0 - p_tail) / n));
}

}  // namespace
}  // namespace exo
