#pragma once
/// An MCAP reader for tests and replay. Opening a file checks its whole structure: magic at both
/// ends, the Header, every record's length against what is left of its section, the Footer, the
/// DataEnd record and the data section CRC, the summary CRC, and that every ChunkIndex points at
/// a Chunk of that length. for_each_message() then decompresses each chunk in file order, checks
/// its uncompressed CRC and its MessageIndex records, and hands its messages over in log-time
/// order (within the chunk).
///
/// Bad input throws McapFormatError naming what is wrong and the file offset where it is. No
/// length field is trusted before it is checked against the bytes actually present; a chunk's
/// uncompressed size is also capped by ReaderOptions::max_chunk_uncompressed_bytes.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mcap/mcap_format.h"

namespace exo::mcap {

class McapFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReaderOptions {
  /// Refuse chunks that claim to decompress to more than this (a corrupt or hostile size field).
  std::uint64_t max_chunk_uncompressed_bytes = std::uint64_t{1} << 30;
};

struct SchemaRecord {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::vector<std::byte> data;
};

struct ChannelRecord {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct StatisticsRecord {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndexRecord {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct SummaryOffsetRecord {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

struct FooterRecord {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

/// One message; `data` points into the reader's buffers and is valid only during the callback.
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::byte> data;
};

class McapReader {
 public:
  /// Takes the whole file and validates its structure (see the file comment); throws
  /// McapFormatError on the first problem.
  explicit McapReader(std::vector<std::byte> file, ReaderOptions options = {});
  /// Reads `path` (std::runtime_error naming it if it cannot be read) and validates it.
  static McapReader open_file(const std::string& path, ReaderOptions options = {});

  /// Calls `on_message` for every message: chunks in file order, messages within a chunk by log
  /// time (ties in file order); messages outside chunks in file order. Checks each chunk's CRC
  /// and that every message's channel is known. Throws McapFormatError.
  void for_each_message(const std::function<void(const MessageView&)>& on_message) const;

  [[nodiscard]] const std::string& profile() const { return profile_; }
  [[nodiscard]] const std::string& library() const { return library_; }
  [[nodiscard]] const FooterRecord& footer() const { return footer_; }
  [[nodiscard]] std::uint32_t data_section_crc() const { return data_section_crc_; }
  /// Summary contents (empty if the file has no summary section).
  [[nodiscard]] const std::map<std::uint16_t, SchemaRecord>& schemas() const { return schemas_; }
  [[nodiscard]] const std::map<std::uint16_t, ChannelRecord>& channels() const { return channels_; }
  [[nodiscard]] bool has_statistics() const { return has_statistics_; }
  [[nodiscard]] const StatisticsRecord& statistics() const { return statistics_; }
  [[nodiscard]] const std::vector<ChunkIndexRecord>& chunk_indexes() const { return chunk_indexes_; }
  [[nodiscard]] const std::vector<SummaryOffsetRecord>& summary_offsets() const { return summary_offsets_; }
  /// Chunks found walking the data section (offset of each Chunk record).
  [[nodiscard]] const std::vector<std::uint64_t>& chunk_offsets() const { return chunk_offsets_; }

 private:
  void read_data_section();
  void read_summary_section(std::uint64_t begin, std::uint64_t end);
  /// Every MessageIndex entry of the chunk must name one of its messages (channel and log time
  /// as `message_at` reports them for a position) and together they must list all of them.
  void check_message_indexes(
      const ChunkIndexRecord& index, std::size_t message_count,
      const std::function<std::optional<std::pair<std::uint16_t, std::uint64_t>>(std::uint64_t)>& message_at) const;

  std::vector<std::byte> file_;
  ReaderOptions options_;
  std::string profile_;
  std::string library_;
  FooterRecord footer_;
  std::uint64_t data_end_offset_ = 0;
  std::uint32_t data_section_crc_ = 0;
  std::map<std::uint16_t, SchemaRecord> schemas_;
  std::map<std::uint16_t, ChannelRecord> channels_;
  bool has_statistics_ = false;
  StatisticsRecord statistics_;
  std::vector<ChunkIndexRecord> chunk_indexes_;
  std::map<std::uint64_t, std::size_t> chunk_index_by_offset_;  ///< chunk offset -> chunk_indexes_
  std::vector<SummaryOffsetRecord> summary_offsets_;
  std::vector<std::uint64_t> chunk_offsets_;
  /// Offsets of the data section's Chunk, Message and Channel records, in file order.
  std::vector<std::uint64_t> data_records_;
};

}  // namespace exo::mcap
