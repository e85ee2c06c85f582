#pragma once
/// A chunked, indexed MCAP writer (format major version 0). Layout of what it writes:
///   Magic Header [Chunk MessageIndex...]... DataEnd
///   Schema... Channel... Statistics ChunkIndex... SummaryOffset... Footer Magic
/// Schemas and channels go into the chunk open when they are added (so a streaming reader meets
/// them before their messages) and again into the summary; every chunk is followed by one
/// MessageIndex per channel that has messages in it and listed by a ChunkIndex in the summary.
///
/// Allocation: the constructor reserves the chunk buffer (chunk_size_bytes plus one message
/// index entry per 31 bytes of chunk, the smallest message record) and the compression buffer.
/// In steady state write_message() allocates nothing unless one message is bigger than what is
/// left of the reserved chunk buffer. What does allocate: add_schema()/add_channel() (set-up),
/// one ChunkIndex entry per finished chunk (about 100 bytes per chunk_size_bytes of data), and
/// finish(). The sink may allocate on its own (MemoryByteSink grows; FileByteSink does not).
///
/// Errors: the first failed sink write (or compression failure) is kept in error() and every
/// later call returns false without writing, so a file is never silently missing data.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mcap/byte_sink.h"
#include "mcap/compression.h"
#include "mcap/crc32.h"
#include "mcap/mcap_format.h"

namespace exo::mcap {

struct WriterOptions {
  std::string profile;          ///< Header profile ("" or a well-known one such as "ros2").
  std::string library = "exo";  ///< Header library: the writer's name and version.
  /// A chunk is closed once its uncompressed records reach this size.
  std::size_t chunk_size_bytes = std::size_t{1} << 20;
  Compression compression = Compression::none;
};

/// Counts the writer keeps for the Statistics record (also readable while writing).
struct WriterStatistics {
  std::uint64_t message_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;  ///< 0 while there are no messages
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t bytes_written = 0;  ///< bytes handed to the sink so far
};

class McapWriter {
 public:
  /// Writes the magic and the Header. Throws std::invalid_argument if the compression is not
  /// available in this build (compression_available()) or chunk_size_bytes is 0.
  McapWriter(ByteSink& sink, WriterOptions options);
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema; returns its id (1, 2, ...). Throws std::length_error past 65535 schemas.
  std::uint16_t add_schema(std::string name, std::string encoding, std::span<const std::byte> data);
  /// Registers a channel (schema_id 0: no schema); returns its id (0, 1, ...). Throws
  /// std::invalid_argument for an unknown schema id, std::length_error past 65536 channels.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                            std::map<std::string, std::string> metadata = {});

  /// Appends one message to the open chunk (closing the chunk when it is full). False if the
  /// writer has failed or is finished (error() says why). Throws std::invalid_argument for a
  /// channel id add_channel() did not return.
  bool write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::span<const std::byte> data);

  /// Closes the last chunk and writes DataEnd, the summary, the summary offsets, the Footer and
  /// the trailing magic. False if anything failed (error()). Later calls return the same result.
  bool finish();

  [[nodiscard]] bool ok() const { return error_.empty(); }
  /// The first failure, naming what failed; empty while everything succeeded.
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const WriterStatistics& statistics() const { return statistics_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name;
    std::string encoding;
    std::vector<std::byte> data;
  };
  struct Channel {
    std::uint16_t id;
    std::uint16_t schema_id;
    std::string topic;
    std::string message_encoding;
    std::map<std::string, std::string> metadata;
    std::uint64_t message_count = 0;
    std::uint32_t messages_in_chunk = 0;
  };
  struct IndexEntry {
    std::uint16_t channel_id;
    std::uint64_t log_time_ns;
    std::uint64_t offset;  ///< of the Message record in the uncompressed chunk records
  };
  struct ChunkIndex {
    std::uint64_t message_start_time_ns;
    std::uint64_t message_end_time_ns;
    std::uint64_t chunk_start_offset;
    std::uint64_t chunk_length;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
    std::uint64_t message_index_length;
    std::uint64_t compressed_size;
    std::uint64_t uncompressed_size;
  };

  bool emit(std::span<const std::byte> bytes);
  bool fail(std::string why);
  bool flush_chunk();
  void append_schema(std::vector<std::byte>& out, const Schema& schema) const;
  void append_channel(std::vector<std::byte>& out, const Channel& channel) const;

  ByteSink& sink_;
  WriterOptions options_;
  ChunkCompressor compressor_;
  std::string error_;
  bool finished_ = false;
  bool finish_result_ = false;

  std::uint64_t offset_ = 0;  ///< bytes written so far = offset of the next byte in the file
  std::uint32_t crc_state_ = kCrc32Initial;  ///< running CRC of the section being written

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  WriterStatistics statistics_;

  std::vector<std::byte> chunk_records_;     ///< the open chunk's uncompressed records
  std::vector<std::byte> compressed_;        ///< the compressed records of the chunk being closed
  std::vector<std::byte> record_scratch_;    ///< chunk prefix and message index records
  std::vector<IndexEntry> chunk_index_entries_;
  std::uint64_t chunk_start_time_ns_ = 0;
  std::uint64_t chunk_end_time_ns_ = 0;
  std::uint32_t chunk_message_count_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
};

}  // namespace exo::mcap
