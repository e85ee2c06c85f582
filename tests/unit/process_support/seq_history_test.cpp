// SeqHistory: the 64-bit masks of recent seqs, with nothing carried over from seqs long gone.
#include "process_support/seq_history.h"

#include <gtest/gtest.h>

namespace exo {
namespace {

TEST(SeqHistory, BitIIsTheSeqOneAndIBeforeAndNothingBelowZero) {
  SeqHistory h;
  EXPECT_EQ(h.mask_before(0), 0u);
  h.mark(0);
  h.mark(2);
  h.mark(3);
  EXPECT_EQ(h.mask_before(4), 0b1011u);  // 3 (bit 0), 2 (bit 1), 0 (bit 3)
  EXPECT_EQ(h.mask_before(1), 0b1u);
  EXPECT_EQ(h.mask_before(3), 0b101u);    // 2 (bit 0), not 1, 0 (bit 2)
}

TEST(SeqHistory, ReachesBack64AndNoFurther) {
  SeqHistory h;
  h.mark(1000 - 64);  // bit 63 of 1000
  h.mark(1000 - 65);  // out of reach
  EXPECT_EQ(h.mask_before(1000), std::uint64_t{1} << 63);
}

TEST(SeqHistory, AMarkLongAgoDoesNotPassForARecentSeqInItsSlot) {
  SeqHistory h;
  h.mark(5);
  // 5 + 128 shares seq 5's slot: 133 was never marked.
  EXPECT_EQ(h.mask_before(134), 0u);
  h.mark(133);
  EXPECT_EQ(h.mask_before(134), 1u);
  EXPECT_EQ(h.mask_before(6), 0u);  // 5's slot now holds 133
}

}  // namespace
}  // namespace exo
