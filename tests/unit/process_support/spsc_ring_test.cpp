#include "process_support/spsc_ring.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <thread>

namespace exo {
namespace {

TEST(SpscRing, RejectsACapacityThatIsNotAPowerOfTwo) {
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(6), std::invalid_argument);
  EXPECT_NO_THROW(SpscRing<int>(8));
}

TEST(SpscRing, IsFirstInFirstOutAndRefusesWhenFull) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99));  // full: refused, nothing overwritten
  EXPECT_EQ(ring.size(), 4u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
  EXPECT_EQ(v, 3);  // a failed pop leaves `out` alone
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint64_t> ring(8);
  std::uint64_t next_out = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    if (i % 3 != 0) {  // the ring fills and drains unevenly
      std::uint64_t v = 0;
      while (ring.size() > 2 && ring.try_pop(v)) ASSERT_EQ(v, next_out++);
    }
  }
  std::uint64_t v = 0;
  while (ring.try_pop(v)) ASSERT_EQ(v, next_out++);
  EXPECT_EQ(next_out, 1000u);
}

// Two threads, a small ring: every value arrives once, in order, and whole (a torn copy of the
// three fields would break their relation).
TEST(SpscRing, TwoThreadsHandOverEveryValueInOrder) {
  struct Triple {
    std::uint64_t a = 0, b = 0, c = 0;
  };
  SpscRing<Triple> ring(16);
  constexpr std::uint64_t count = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < count; ++i) {
      const Triple t{i, i * 3 + 1, ~i};
      while (!ring.try_push(t)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  Triple t;
  while (expected < count) {
    if (!ring.try_pop(t)) continue;
    ASSERT_EQ(t.a, expected);
    ASSERT_EQ(t.b, expected * 3 + 1);
    ASSERT_EQ(t.c, ~expected);
    ++expected;
  }
  producer.join();
  EXPECT_FALSE(ring.try_pop(t));
}

}  // namespace
}  // namespace exo
