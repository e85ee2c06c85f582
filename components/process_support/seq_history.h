#pragma once
/// Which of the recent sample indices (seq) an event happened to, e.g. "this input reached the
/// process" or "its output was sent", as the 64-bit masks a reactive process puts in its output
/// (StateEstimate/TorqueCommand inputs_seen_mask, outputs_published_mask). The monitor reads them
/// to tell where the chain broke for a sample without a command (docs/dds.md, "Why a sample has
/// no command"). Fixed size, no allocation, no lock.

#include <array>
#include <cstdint>

namespace exo {

class SeqHistory {
 public:
  /// How far back mask_before() looks.
  static constexpr std::uint64_t mask_span = 64;

  void mark(std::uint64_t seq) noexcept { slots_[seq % slots_.size()] = seq + 1; }

  /// Bit i (i < 64) is set if seq − 1 − i was marked (nothing below seq 0).
  [[nodiscard]] std::uint64_t mask_before(std::uint64_t seq) const noexcept {
    std::uint64_t mask = 0;
    for (std::uint64_t i = 0; i < mask_span && i < seq; ++i) {
      const std::uint64_t earlier = seq - 1 - i;
      if (slots_[earlier % slots_.size()] == earlier + 1) mask |= std::uint64_t{1} << i;
    }
    return mask;
  }

 private:
  // Twice the span: a mark 64..127 behind never aliases one inside the span. A slot holds seq + 1
  // (0: empty).
  std::array<std::uint64_t, 2 * mask_span> slots_{};
};

}  // namespace exo
