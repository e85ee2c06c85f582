#pragma once
/// CRC-32 as MCAP uses it (the ISO-HDLC / zlib polynomial 0xEDB88320, reflected, initial value and
/// final xor 0xFFFFFFFF). Incremental: crc32_update() over pieces equals one crc32() over the whole.

#include <cstddef>
#include <cstdint>
#include <span>

namespace exo::mcap {

/// Running state of a CRC-32 computation; start with kCrc32Initial, finish with crc32_final().
inline constexpr std::uint32_t kCrc32Initial = 0xFFFFFFFFu;

/// Adds `bytes` to a running CRC state (no allocation; slicing-by-8 tables built at compile time).
std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> bytes) noexcept;

inline std::uint32_t crc32_final(std::uint32_t state) noexcept { return state ^ 0xFFFFFFFFu; }

inline std::uint32_t crc32(std::span<const std::byte> bytes) noexcept {
  return crc32_final(crc32_update(kCrc32Initial, bytes));
}

}  // namespace exo::mcap
