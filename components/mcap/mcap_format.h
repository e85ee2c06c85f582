#pragma once
/// The MCAP container format's constants (major version 0): magic bytes, record opcodes and the
/// fixed sizes the writer and reader share. The field layouts themselves are in mcap_writer.cpp
/// (encoding) and mcap_reader.cpp (decoding), one function per record.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace exo::mcap {

/// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': the first and last eight bytes of every file.
inline constexpr std::array<std::byte, 8> kMagic = {
    std::byte{0x89}, std::byte{'M'}, std::byte{'C'}, std::byte{'A'},
    std::byte{'P'},  std::byte{'0'}, std::byte{'\r'}, std::byte{'\n'}};

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

/// Every record: opcode (1 byte) + content length (uint64 little-endian) + content.
inline constexpr std::size_t kRecordPrefixBytes = 1 + 8;
/// Footer content: summary_start, summary_offset_start (uint64 each), summary_crc (uint32).
inline constexpr std::size_t kFooterContentBytes = 8 + 8 + 4;
/// The footer record and the trailing magic: the fixed-size tail of every file.
inline constexpr std::size_t kFooterAndMagicBytes =
    kRecordPrefixBytes + kFooterContentBytes + kMagic.size();
/// Message content before its data: channel_id, sequence, log_time, publish_time.
inline constexpr std::size_t kMessageFixedBytes = 2 + 4 + 8 + 8;

/// How a chunk's records are compressed; the names are the ones the format registers.
enum class Compression { none, zstd, lz4 };

inline constexpr std::string_view compression_name(Compression compression) {
  switch (compression) {
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
    case Compression::none: break;
  }
  return "";
}

inline std::optional<Compression> compression_from_name(std::string_view name) {
  if (name.empty()) return Compression::none;
  if (name == "zstd") return Compression::zstd;
  if (name == "lz4") return Compression::lz4;
  return std::nullopt;
}

}  // namespace exo::mcap
