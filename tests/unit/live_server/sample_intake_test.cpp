#include "live_server/sample_intake.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <thread>
#include <vector>

#include "allocation_guard.h"

namespace exo::live {
namespace {

std::array<std::byte, 8> bytes_of(std::uint64_t value) {
  std::array<std::byte, 8> out{};
  for (int i = 0; i < 8; ++i) out[static_cast<std::size_t>(i)] = static_cast<std::byte>((value >> (8 * i)) & 0xFF);
  return out;
}

std::uint64_t value_of(std::span<const std::byte> bytes) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < bytes.size() && i < 8; ++i) value |= std::to_integer<std::uint64_t>(bytes[i]) << (8 * i);
  return value;
}

TEST(SampleIntake, HandsSamplesOverInOrderAndRefusesWhenFull) {
  SampleIntake intake(3, 8);
  for (std::uint64_t k = 0; k < 3; ++k) EXPECT_TRUE(intake.push(static_cast<std::uint32_t>(k), 100 + k, bytes_of(k)));
  EXPECT_FALSE(intake.push(9, 0, bytes_of(9)));
  SampleIntake::Sample sample;
  for (std::uint64_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(intake.pop(sample));
    EXPECT_EQ(sample.channel, k);
    EXPECT_EQ(sample.timestamp_ns, 100 + k);
    EXPECT_EQ(value_of(sample.payload), k);
  }
  EXPECT_FALSE(intake.pop(sample));
  EXPECT_TRUE(intake.push(4, 104, bytes_of(4)));  // the slots came back
}

TEST(SampleIntake, RefusesAPayloadLongerThanItsSlots) {
  SampleIntake intake(4, 4);
  const std::array<std::byte, 5> too_long{};
  EXPECT_FALSE(intake.push(0, 0, too_long));
  EXPECT_TRUE(intake.push(0, 0, std::span<const std::byte>(too_long).first(4)));
  EXPECT_TRUE(intake.push(0, 0, {}));
}

TEST(SampleIntake, RejectsZeroSizes) {
  EXPECT_THROW(SampleIntake(0, 8), std::invalid_argument);
  EXPECT_THROW(SampleIntake(8, 0), std::invalid_argument);
}

TEST(SampleIntake, PushAllocatesNothing) {
  SampleIntake intake(64, 256);
  const std::array<std::byte, 256> payload{};
  exo::testing::AllocationGuard guard;
  for (int k = 0; k < 64; ++k) ASSERT_TRUE(intake.push(1, static_cast<std::uint64_t>(k), payload));
  EXPECT_FALSE(intake.push(1, 0, payload));
  EXPECT_EQ(guard.allocations(), 0u);
}

// Two producers and one consumer: every sample arrives exactly once, each producer's in order.
TEST(SampleIntake, TwoProducersAndOneConsumerLoseNothingAccepted) {
  SampleIntake intake(16, 8);
  constexpr std::uint64_t kPerProducer = 20000;
  std::atomic<std::uint64_t> accepted{0};
  auto produce = [&](std::uint32_t channel) {
    for (std::uint64_t k = 0; k < kPerProducer; ++k) {
      while (!intake.push(channel, k, bytes_of(k))) std::this_thread::yield();
      accepted.fetch_add(1);
    }
  };
  std::thread a(produce, 0u);
  std::thread b(produce, 1u);
  std::array<std::uint64_t, 2> next{0, 0};
  std::uint64_t received = 0;
  SampleIntake::Sample sample;
  while (received < 2 * kPerProducer) {
    if (!intake.pop(sample)) {
      std::this_thread::yield();
      continue;
    }
    ASSERT_LT(sample.channel, 2u);
    EXPECT_EQ(sample.timestamp_ns, next[sample.channel]);
    EXPECT_EQ(value_of(sample.payload), next[sample.channel]);
    ++next[sample.channel];
    ++received;
  }
  a.join();
  b.join();
  EXPECT_EQ(accepted.load(), 2 * kPerProducer);
  EXPECT_FALSE(intake.pop(sample));
}

}  // namespace
}  // namespace exo::live
