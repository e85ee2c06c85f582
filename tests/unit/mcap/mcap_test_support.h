#pragma once
// Helpers shared by the MCAP tests: payloads, little-endian patches, CRC fix-ups.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mcap/crc32.h"
#include "mcap/mcap_format.h"

namespace exo::mcap::test {

/// A deterministic payload whose bytes depend on the message index, of varying length.
inline std::vector<std::byte> payload_for(std::uint64_t index, std::size_t size) {
  std::vector<std::byte> bytes(size);
  std::uint64_t state = index * 0x9E3779B97F4A7C15ull + 1;
  for (auto& b : bytes) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    b = static_cast<std::byte>(state & 0xFFu);
  }
  return bytes;
}

inline std::uint64_t read_u64(const std::vector<std::byte>& bytes, std::size_t at) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < 8; ++i) value |= static_cast<std::uint64_t>(bytes[at + i]) << (8 * i);
  return value;
}

inline void write_le(std::vector<std::byte>& bytes, std::size_t at, std::uint64_t value, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) bytes[at + i] = static_cast<std::byte>((value >> (8 * i)) & 0xFFu);
}

/// Offset of the DataEnd record, found from the footer's summary_start (the writer puts the
/// 13-byte DataEnd right before the summary).
inline std::size_t data_end_offset(const std::vector<std::byte>& file) {
  const std::size_t footer = file.size() - kFooterAndMagicBytes;
  return static_cast<std::size_t>(read_u64(file, footer + kRecordPrefixBytes)) - 13;
}

/// Recomputes the DataEnd's data section CRC after a test patched the data section, so the
/// damage is left for a later check to find.
inline void fix_data_section_crc(std::vector<std::byte>& file) {
  const std::size_t data_end = data_end_offset(file);
  write_le(file, data_end + kRecordPrefixBytes, crc32(std::span<const std::byte>(file).first(data_end)), 4);
}

}  // namespace exo::mcap::test
