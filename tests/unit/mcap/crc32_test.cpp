#include "mcap/crc32.h"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "mcap_test_support.h"

namespace exo::mcap {
namespace {

std::span<const std::byte> bytes_of(std::string_view text) {
  return {reinterpret_cast<const std::byte*>(text.data()), text.size()};
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  // The CRC-32/ISO-HDLC catalogue check value of "123456789".
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
}

TEST(Crc32, IncrementalUpdatesEqualOneComputationAtEverySplit) {
  const std::vector<std::byte> data = test::payload_for(7, 1000);
  const std::uint32_t whole = crc32(data);
  for (std::size_t split = 0; split <= data.size(); split += 37) {
    std::uint32_t state = kCrc32Initial;
    state = crc32_update(state, std::span<const std::byte>(data).first(split));
    state = crc32_update(state, std::span<const std::byte>(data).subspan(split));
    EXPECT_EQ(crc32_final(state), whole) << "split at " << split;
  }
}

TEST(Crc32, SlicedPathEqualsBytewiseReference) {
  const std::vector<std::byte> data = test::payload_for(3, 4099);
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::byte b : data) {
    c ^= static_cast<std::uint32_t>(b);
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  EXPECT_EQ(crc32(data), c ^ 0xFFFFFFFFu);
}

}  // namespace
}  // namespace exo::mcap
