#include "mcap/mcap_reader.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <string_view>

#include "mcap/compression.h"
#include "mcap/crc32.h"

namespace exo::mcap {
namespace {

std::string hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

std::string opcode_text(std::uint8_t opcode) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02x", opcode);
  return text;
}

[[noreturn]] void fail_at(std::uint64_t offset, const std::string& what) {
  throw McapFormatError("MCAP error at offset " + std::to_string(offset) + ": " + what);
}

/// Bounds-checked little-endian reads over one record's content (or a section); `base` is the
/// file offset of bytes[0], so errors name the file offset.
class Cursor {
 public:
  Cursor(std::span<const std::byte> bytes, std::uint64_t base, std::string_view what)
      : bytes_(bytes), base_(base), what_(what) {}

  [[nodiscard]] std::uint64_t remaining() const { return bytes_.size() - position_; }
  [[nodiscard]] bool at_end() const { return position_ == bytes_.size(); }
  [[nodiscard]] std::uint64_t offset() const { return base_ + position_; }

  std::span<const std::byte> take(std::uint64_t size, std::string_view field) {
    if (size > remaining()) {
      fail_at(offset(), std::string(what_) + ": field " + std::string(field) + " needs " + std::to_string(size) +
                            " bytes, only " + std::to_string(remaining()) + " remain");
    }
    const auto piece = bytes_.subspan(position_, size);
    position_ += size;
    return piece;
  }

  template <typename T>
  T le(std::string_view field) {
    const auto piece = take(sizeof(T), field);
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) value |= static_cast<std::uint64_t>(piece[i]) << (8 * i);
    return static_cast<T>(value);
  }
  std::uint8_t u8(std::string_view field) { return le<std::uint8_t>(field); }
  std::uint16_t u16(std::string_view field) { return le<std::uint16_t>(field); }
  std::uint32_t u32(std::string_view field) { return le<std::uint32_t>(field); }
  std::uint64_t u64(std::string_view field) { return le<std::uint64_t>(field); }

  std::string string(std::string_view field) {
    const std::uint32_t size = u32(field);
    const auto piece = take(size, field);
    return {reinterpret_cast<const char*>(piece.data()), piece.size()};
  }

  /// A uint32-length-prefixed map or array: a sub-cursor over exactly its bytes.
  Cursor prefixed(std::string_view field) {
    const std::uint32_t size = u32(field);
    const std::uint64_t start = offset();
    return {take(size, field), start, what_};
  }

 private:
  std::span<const std::byte> bytes_;
  std::uint64_t base_;
  std::string_view what_;
  std::uint64_t position_ = 0;
};

struct Record {
  std::uint8_t opcode;
  std::uint64_t offset;   ///< of the opcode byte
  std::uint64_t length;   ///< whole record, prefix included
  std::span<const std::byte> content;
  std::uint64_t content_offset;
};

/// The next record of a section; its declared length is checked against the bytes left in the
/// section before anything is read from it.
Record next_record(Cursor& section, std::string_view section_name) {
  const std::uint64_t offset = section.offset();
  if (section.remaining() < kRecordPrefixBytes) {
    fail_at(offset, std::string(section_name) + " ends inside a record prefix (" + std::to_string(section.remaining()) +
                        " bytes left, 9 needed)");
  }
  const std::uint8_t opcode = section.u8("opcode");
  const std::uint64_t length = section.u64("record length");
  if (opcode == 0) fail_at(offset, "record with opcode 0x00 (invalid) in the " + std::string(section_name));
  if (length > section.remaining()) {
    fail_at(offset, "record (opcode " + opcode_text(opcode) + ") declares " + std::to_string(length) +
                        " content bytes, only " + std::to_string(section.remaining()) + " remain in the " +
                        std::string(section_name));
  }
  const std::uint64_t content_offset = section.offset();
  return {opcode, offset, kRecordPrefixBytes + length, section.take(length, "record content"), content_offset};
}

SchemaRecord parse_schema(const Record& record) {
  Cursor c(record.content, record.content_offset, "Schema record");
  SchemaRecord schema;
  schema.id = c.u16("id");
  schema.name = c.string("name");
  schema.encoding = c.string("encoding");
  const auto data = c.take(c.u32("data length"), "data");
  schema.data.assign(data.begin(), data.end());
  return schema;
}

ChannelRecord parse_channel(const Record& record) {
  Cursor c(record.content, record.content_offset, "Channel record");
  ChannelRecord channel;
  channel.id = c.u16("id");
  channel.schema_id = c.u16("schema_id");
  channel.topic = c.string("topic");
  channel.message_encoding = c.string("message_encoding");
  Cursor map = c.prefixed("metadata");
  while (!map.at_end()) {
    std::string key = map.string("metadata key");
    channel.metadata[std::move(key)] = map.string("metadata value");
  }
  return channel;
}

MessageView parse_message(const Record& record) {
  Cursor c(record.content, record.content_offset, "Message record");
  MessageView message;
  message.channel_id = c.u16("channel_id");
  message.sequence = c.u32("sequence");
  message.log_time_ns = c.u64("log_time");
  message.publish_time_ns = c.u64("publish_time");
  message.data = c.take(c.remaining(), "data");
  return message;
}

struct ChunkHeader {
  std::uint64_t message_start_time_ns;
  std::uint64_t message_end_time_ns;
  std::uint64_t uncompressed_size;
  std::uint32_t uncompressed_crc;
  Compression compression;
  std::span<const std::byte> records;
  std::uint64_t records_offset;
};

ChunkHeader parse_chunk(const Record& record) {
  Cursor c(record.content, record.content_offset, "Chunk record");
  ChunkHeader chunk{};
  chunk.message_start_time_ns = c.u64("message_start_time");
  chunk.message_end_time_ns = c.u64("message_end_time");
  chunk.uncompressed_size = c.u64("uncompressed_size");
  chunk.uncompressed_crc = c.u32("uncompressed_crc");
  const std::uint64_t compression_at = c.offset();
  const std::string compression = c.string("compression");
  const auto known = compression_from_name(compression);
  if (!known) fail_at(compression_at, "chunk with unknown compression \"" + compression + "\"");
  chunk.compression = *known;
  const std::uint64_t records_size = c.u64("records length");
  chunk.records_offset = c.offset();
  chunk.records = c.take(records_size, "records");
  return chunk;
}

void parse_message_index(const Record& record) {
  Cursor c(record.content, record.content_offset, "MessageIndex record");
  c.u16("channel_id");
  Cursor entries = c.prefixed("records");
  if (entries.remaining() % 16 != 0) {
    fail_at(entries.offset(), "MessageIndex records array of " + std::to_string(entries.remaining()) +
                                  " bytes is not a whole number of (timestamp, offset) pairs");
  }
}

}  // namespace

McapReader McapReader::open_file(const std::string& path, ReaderOptions options) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("cannot open MCAP file " + path);
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error("cannot read the size of MCAP file " + path);
  std::vector<std::byte> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) throw std::runtime_error("cannot read MCAP file " + path);
  try {
    return McapReader(std::move(bytes), options);
  } catch (const McapFormatError& error) {
    throw McapFormatError(path + ": " + error.what());
  }
}

McapReader::McapReader(std::vector<std::byte> file, ReaderOptions options)
    : file_(std::move(file)), options_(options) {
  const std::uint64_t size = file_.size();
  const std::span<const std::byte> all(file_);
  constexpr std::uint64_t kSmallestFile = kMagic.size() + kRecordPrefixBytes + 8 + kFooterAndMagicBytes;
  if (size < kSmallestFile) {
    fail_at(0, "file of " + std::to_string(size) + " bytes is too short to be MCAP (at least " +
                   std::to_string(kSmallestFile) + ")");
  }
  if (!std::equal(kMagic.begin(), kMagic.end(), all.begin())) fail_at(0, "the file does not start with the MCAP magic");
  if (!std::equal(kMagic.begin(), kMagic.end(), all.end() - kMagic.size())) {
    fail_at(size - kMagic.size(), "the file does not end with the MCAP magic (truncated?)");
  }

  const std::uint64_t footer_offset = size - kFooterAndMagicBytes;
  {
    Cursor c(all.subspan(footer_offset, kRecordPrefixBytes + kFooterContentBytes), footer_offset, "Footer record");
    const std::uint8_t opcode = c.u8("opcode");
    const std::uint64_t length = c.u64("record length");
    if (opcode != static_cast<std::uint8_t>(Opcode::footer) || length != kFooterContentBytes) {
      fail_at(footer_offset, "expected the Footer record (opcode 0x02, length 20), found opcode " +
                                 opcode_text(opcode) + " length " + std::to_string(length));
    }
    footer_.summary_start = c.u64("summary_start");
    footer_.summary_offset_start = c.u64("summary_offset_start");
    footer_.summary_crc = c.u32("summary_crc");
  }
  const std::uint64_t header_end = kMagic.size() + kRecordPrefixBytes;
  if (footer_.summary_start != 0 && (footer_.summary_start < header_end || footer_.summary_start > footer_offset)) {
    fail_at(footer_offset, "Footer summary_start " + std::to_string(footer_.summary_start) + " lies outside the file");
  }
  if (footer_.summary_offset_start != 0 &&
      (footer_.summary_offset_start < std::max(footer_.summary_start, header_end) ||
       footer_.summary_offset_start > footer_offset)) {
    fail_at(footer_offset,
            "Footer summary_offset_start " + std::to_string(footer_.summary_offset_start) + " lies outside the summary");
  }

  const std::uint64_t data_end_limit = footer_.summary_start != 0          ? footer_.summary_start
                                       : footer_.summary_offset_start != 0 ? footer_.summary_offset_start
                                                                           : footer_offset;
  {
    Cursor data(all.subspan(kMagic.size(), data_end_limit - kMagic.size()), kMagic.size(), "data section");
    const Record header = next_record(data, "data section");
    if (header.opcode != static_cast<std::uint8_t>(Opcode::header)) {
      fail_at(header.offset, "the first record is opcode " + opcode_text(header.opcode) + ", not the Header (0x01)");
    }
    Cursor c(header.content, header.content_offset, "Header record");
    profile_ = c.string("profile");
    library_ = c.string("library");

    bool data_end_seen = false;
    while (!data.at_end()) {
      const Record record = next_record(data, "data section");
      switch (static_cast<Opcode>(record.opcode)) {
        case Opcode::data_end: {
          Cursor end(record.content, record.content_offset, "DataEnd record");
          data_section_crc_ = end.u32("data_section_crc");
          data_end_offset_ = record.offset;
          data_end_seen = true;
          break;
        }
        case Opcode::chunk:
          parse_chunk(record);
          chunk_offsets_.push_back(record.offset);
          data_records_.push_back(record.offset);
          break;
        case Opcode::message:
          parse_message(record);
          data_records_.push_back(record.offset);
          break;
        case Opcode::channel:
          parse_channel(record);
          data_records_.push_back(record.offset);
          break;
        case Opcode::schema: parse_schema(record); break;
        case Opcode::message_index: parse_message_index(record); break;
        case Opcode::header:
        case Opcode::footer:
        case Opcode::chunk_index:
        case Opcode::attachment_index:
        case Opcode::statistics:
        case Opcode::metadata_index:
        case Opcode::summary_offset:
          fail_at(record.offset, "record opcode " + opcode_text(record.opcode) + " does not belong in the data section");
        default: break;  // attachments, metadata and private records are skipped
      }
      if (data_end_seen) break;
    }
    if (!data_end_seen) fail_at(data.offset(), "the data section has no DataEnd record");
    if (!data.at_end()) {
      fail_at(data.offset(), "records follow the DataEnd record before the summary (" + std::to_string(data.remaining()) +
                                 " bytes)");
    }
  }
  if (data_section_crc_ != 0) {
    const std::uint32_t computed = crc32(all.first(data_end_offset_));
    if (computed != data_section_crc_) {
      fail_at(data_end_offset_, "data section CRC mismatch: DataEnd holds " + hex32(data_section_crc_) + ", bytes 0.." +
                                    std::to_string(data_end_offset_) + " compute to " + hex32(computed));
    }
  }

  const std::uint64_t summary_begin = footer_.summary_start != 0 ? footer_.summary_start : data_end_limit;
  if (footer_.summary_crc != 0) {
    const std::uint64_t covered_end = footer_offset + kRecordPrefixBytes + 16;
    const std::uint32_t computed = crc32(all.subspan(summary_begin, covered_end - summary_begin));
    if (computed != footer_.summary_crc) {
      fail_at(footer_offset, "summary CRC mismatch: Footer holds " + hex32(footer_.summary_crc) + ", bytes " +
                                 std::to_string(summary_begin) + ".." + std::to_string(covered_end) + " compute to " +
                                 hex32(computed));
    }
  }
  if (footer_.summary_start != 0) {
    read_summary_section(footer_.summary_start,
                         footer_.summary_offset_start != 0 ? footer_.summary_offset_start : footer_offset);
  }
  if (footer_.summary_offset_start != 0) {
    Cursor section(all.subspan(footer_.summary_offset_start, footer_offset - footer_.summary_offset_start),
                   footer_.summary_offset_start, "summary offset section");
    while (!section.at_end()) {
      const Record record = next_record(section, "summary offset section");
      if (record.opcode != static_cast<std::uint8_t>(Opcode::summary_offset)) continue;
      Cursor c(record.content, record.content_offset, "SummaryOffset record");
      SummaryOffsetRecord offset;
      offset.group_opcode = c.u8("group_opcode");
      offset.group_start = c.u64("group_start");
      offset.group_length = c.u64("group_length");
      if (offset.group_start < summary_begin || offset.group_start > footer_offset ||
          offset.group_length > footer_offset - offset.group_start) {
        fail_at(record.offset, "SummaryOffset group lies outside the summary section");
      }
      summary_offsets_.push_back(offset);
    }
  }

  // Every ChunkIndex must point at a Chunk the data section walk found, with its length and sizes.
  for (std::size_t i = 0; i < chunk_indexes_.size(); ++i) {
    const ChunkIndexRecord& index = chunk_indexes_[i];
    chunk_index_by_offset_[index.chunk_start_offset] = i;
    if (!std::binary_search(chunk_offsets_.begin(), chunk_offsets_.end(), index.chunk_start_offset)) {
      fail_at(index.chunk_start_offset, "a ChunkIndex points here, but there is no Chunk record here");
    }
    Cursor at(all.subspan(index.chunk_start_offset), index.chunk_start_offset, "chunk");
    const Record record = next_record(at, "chunk");
    const ChunkHeader chunk = parse_chunk(record);
    if (record.length != index.chunk_length || chunk.records.size() != index.compressed_size ||
        chunk.uncompressed_size != index.uncompressed_size ||
        compression_name(chunk.compression) != index.compression) {
      fail_at(index.chunk_start_offset, "the Chunk record disagrees with its ChunkIndex (length, sizes or compression)");
    }
    for (const auto& [channel_id, offset] : index.message_index_offsets) {
      const std::uint64_t indexes_begin = index.chunk_start_offset + index.chunk_length;
      if (offset < indexes_begin || offset >= indexes_begin + index.message_index_length || offset >= size ||
          file_[offset] != static_cast<std::byte>(Opcode::message_index)) {
        fail_at(offset, "ChunkIndex names a MessageIndex for channel " + std::to_string(channel_id) +
                            " here, but there is none");
      }
    }
  }
}

void McapReader::read_summary_section(std::uint64_t begin, std::uint64_t end) {
  Cursor section(std::span<const std::byte>(file_).subspan(begin, end - begin), begin, "summary section");
  while (!section.at_end()) {
    const Record record = next_record(section, "summary section");
    switch (static_cast<Opcode>(record.opcode)) {
      case Opcode::schema: {
        SchemaRecord schema = parse_schema(record);
        if (schema.id != 0) schemas_[schema.id] = std::move(schema);
        break;
      }
      case Opcode::channel: {
        ChannelRecord channel = parse_channel(record);
        channels_[channel.id] = std::move(channel);
        break;
      }
      case Opcode::statistics: {
        if (has_statistics_) fail_at(record.offset, "a second Statistics record");
        Cursor c(record.content, record.content_offset, "Statistics record");
        statistics_.message_count = c.u64("message_count");
        statistics_.schema_count = c.u16("schema_count");
        statistics_.channel_count = c.u32("channel_count");
        statistics_.attachment_count = c.u32("attachment_count");
        statistics_.metadata_count = c.u32("metadata_count");
        statistics_.chunk_count = c.u32("chunk_count");
        statistics_.message_start_time_ns = c.u64("message_start_time");
        statistics_.message_end_time_ns = c.u64("message_end_time");
        Cursor map = c.prefixed("channel_message_counts");
        while (!map.at_end()) {
          const std::uint16_t channel_id = map.u16("channel id");
          statistics_.channel_message_counts[channel_id] = map.u64("message count");
        }
        has_statistics_ = true;
        break;
      }
      case Opcode::chunk_index: {
        Cursor c(record.content, record.content_offset, "ChunkIndex record");
        ChunkIndexRecord index;
        index.message_start_time_ns = c.u64("message_start_time");
        index.message_end_time_ns = c.u64("message_end_time");
        index.chunk_start_offset = c.u64("chunk_start_offset");
        index.chunk_length = c.u64("chunk_length");
        Cursor map = c.prefixed("message_index_offsets");
        while (!map.at_end()) {
          const std::uint16_t channel_id = map.u16("channel id");
          index.message_index_offsets[channel_id] = map.u64("message index offset");
        }
        index.message_index_length = c.u64("message_index_length");
        index.compression = c.string("compression");
        index.compressed_size = c.u64("compressed_size");
        index.uncompressed_size = c.u64("uncompressed_size");
        chunk_indexes_.push_back(std::move(index));
        break;
      }
      case Opcode::header:
      case Opcode::footer:
      case Opcode::message:
      case Opcode::chunk:
      case Opcode::message_index:
      case Opcode::data_end:
        fail_at(record.offset, "record opcode " + opcode_text(record.opcode) + " does not belong in the summary section");
      default: break;  // attachment and metadata indexes, private records
    }
  }
}

void McapReader::check_message_indexes(
    const ChunkIndexRecord& index, std::size_t message_count,
    const std::function<std::optional<std::pair<std::uint16_t, std::uint64_t>>(std::uint64_t)>& message_at) const {
  const std::span<const std::byte> all(file_);
  std::size_t indexed = 0;
  for (const auto& [channel_id, offset] : index.message_index_offsets) {
    Cursor at(all.subspan(offset, data_end_offset_ - offset), offset, "message index");
    const Record record = next_record(at, "data section");
    Cursor c(record.content, record.content_offset, "MessageIndex record");
    if (c.u16("channel_id") != channel_id) {
      fail_at(record.offset, "MessageIndex is not for channel " + std::to_string(channel_id) + " as its ChunkIndex says");
    }
    Cursor entries = c.prefixed("records");
    while (!entries.at_end()) {
      const std::uint64_t entry_at = entries.offset();
      const std::uint64_t log_time_ns = entries.u64("log_time");
      const std::uint64_t position = entries.u64("offset");
      const auto message = message_at(position);
      if (!message || message->first != channel_id || message->second != log_time_ns) {
        fail_at(entry_at, "MessageIndex entry (log time " + std::to_string(log_time_ns) + ", offset " +
                              std::to_string(position) + ") names no message of channel " + std::to_string(channel_id) +
                              " in the chunk at offset " + std::to_string(index.chunk_start_offset));
      }
      ++indexed;
    }
  }
  if (!index.message_index_offsets.empty() && indexed != message_count) {
    fail_at(index.chunk_start_offset, "the chunk holds " + std::to_string(message_count) + " messages, its MessageIndex records list " +
                                          std::to_string(indexed));
  }
}

void McapReader::for_each_message(const std::function<void(const MessageView&)>& on_message) const {
  const std::span<const std::byte> all(file_);
  std::set<std::uint16_t> known_channels;
  for (const auto& [id, channel] : channels_) known_channels.insert(id);
  auto check_channel = [&](const MessageView& message, std::uint64_t offset) {
    if (known_channels.count(message.channel_id) == 0) {
      fail_at(offset, "message on channel " + std::to_string(message.channel_id) + " which has no Channel record");
    }
  };

  std::vector<std::byte> records;
  struct Entry {
    std::uint64_t log_time_ns;
    std::uint64_t position;  ///< in the chunk's records
    std::uint16_t channel_id;
  };
  std::vector<Entry> entries;
  for (const std::uint64_t offset : data_records_) {
    Cursor at(all.subspan(offset, data_end_offset_ - offset), offset, "data section");
    const Record record = next_record(at, "data section");
    if (record.opcode == static_cast<std::uint8_t>(Opcode::channel)) {
      known_channels.insert(parse_channel(record).id);
      continue;
    }
    if (record.opcode == static_cast<std::uint8_t>(Opcode::message)) {
      const MessageView message = parse_message(record);
      check_channel(message, record.offset);
      on_message(message);
      continue;
    }
    const ChunkHeader chunk = parse_chunk(record);
    if (chunk.uncompressed_size > options_.max_chunk_uncompressed_bytes) {
      fail_at(record.offset, "chunk claims " + std::to_string(chunk.uncompressed_size) +
                                 " uncompressed bytes, more than the reader's limit of " +
                                 std::to_string(options_.max_chunk_uncompressed_bytes));
    }
    std::string why;
    if (!decompressed_size_plausible(chunk.compression, chunk.records, chunk.uncompressed_size, why)) {
      fail_at(record.offset, "chunk: " + why);
    }
    records.resize(chunk.uncompressed_size);
    if (!decompress(chunk.compression, chunk.records, records, why)) fail_at(record.offset, "chunk: " + why);
    if (chunk.uncompressed_crc != 0) {
      const std::uint32_t computed = crc32(records);
      if (computed != chunk.uncompressed_crc) {
        fail_at(record.offset, "chunk CRC mismatch: the Chunk holds " + hex32(chunk.uncompressed_crc) +
                                   ", its uncompressed records compute to " + hex32(computed));
      }
    }
    // Offsets inside the decompressed records are relative to the chunk's records field; errors
    // there are reported with the chunk's file offset in front.
    Cursor inner(records, 0, "chunk records");
    entries.clear();
    try {
    while (!inner.at_end()) {
      const std::uint64_t position = inner.offset();
      const Record inner_record = next_record(inner, "chunk records");
      if (inner_record.opcode == static_cast<std::uint8_t>(Opcode::channel)) {
        known_channels.insert(parse_channel(inner_record).id);
      } else if (inner_record.opcode == static_cast<std::uint8_t>(Opcode::message)) {
        const MessageView message = parse_message(inner_record);
        if (message.log_time_ns < chunk.message_start_time_ns || message.log_time_ns > chunk.message_end_time_ns) {
          fail_at(record.offset, "message at chunk position " + std::to_string(position) + " has log time " +
                                     std::to_string(message.log_time_ns) + " outside the chunk's range");
        }
        entries.push_back({message.log_time_ns, position, message.channel_id});
      }
    }
    } catch (const McapFormatError& error) {
      fail_at(record.offset, std::string("inside the chunk (offsets relative to its records): ") + error.what());
    }
    // entries is in position order here: check the chunk's MessageIndex records against it.
    if (const auto index = chunk_index_by_offset_.find(record.offset); index != chunk_index_by_offset_.end()) {
      check_message_indexes(chunk_indexes_[index->second], entries.size(), [&](std::uint64_t position) {
        const auto found = std::lower_bound(entries.begin(), entries.end(), position,
                                            [](const Entry& e, std::uint64_t p) { return e.position < p; });
        return found != entries.end() && found->position == position
                   ? std::optional<std::pair<std::uint16_t, std::uint64_t>>({found->channel_id, found->log_time_ns})
                   : std::nullopt;
      });
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Entry& a, const Entry& b) { return a.log_time_ns < b.log_time_ns; });
    for (const Entry& entry : entries) {
      Cursor one(std::span<const std::byte>(records).subspan(entry.position), entry.position, "chunk records");
      const MessageView message = parse_message(next_record(one, "chunk records"));
      check_channel(message, record.offset);
      on_message(message);
    }
  }
}

}  // namespace exo::mcap
