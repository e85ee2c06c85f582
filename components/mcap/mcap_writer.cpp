#include "mcap/mcap_writer.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

namespace exo::mcap {
namespace {

// Messages up to this size never make the reserved chunk buffer grow (a chunk closes only after
// the message that crosses chunk_size_bytes).
constexpr std::size_t kChunkSlackBytes = 64 * 1024;
// The smallest Message record: prefix plus fixed fields with empty data. Bounds the number of
// message index entries one chunk can need.
constexpr std::size_t kSmallestMessageRecordBytes = kRecordPrefixBytes + kMessageFixedBytes;

void put_u8(std::vector<std::byte>& out, std::uint8_t value) { out.push_back(std::byte{value}); }

template <typename T>
void put_le(std::vector<std::byte>& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<std::byte>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xFFu));
  }
}

void put_u16(std::vector<std::byte>& out, std::uint16_t value) { put_le(out, value); }
void put_u32(std::vector<std::byte>& out, std::uint32_t value) { put_le(out, value); }
void put_u64(std::vector<std::byte>& out, std::uint64_t value) { put_le(out, value); }

void put_bytes(std::vector<std::byte>& out, std::span<const std::byte> bytes) {
  out.insert(out.end(), bytes.begin(), bytes.end());
}

void put_string(std::vector<std::byte>& out, std::string_view text) {
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  const auto* first = reinterpret_cast<const std::byte*>(text.data());
  out.insert(out.end(), first, first + text.size());
}

/// Starts a record whose content length is patched by end_record() once the content is known.
std::size_t begin_record(std::vector<std::byte>& out, Opcode opcode) {
  put_u8(out, static_cast<std::uint8_t>(opcode));
  const std::size_t length_at = out.size();
  put_u64(out, 0);
  return length_at;
}

void end_record(std::vector<std::byte>& out, std::size_t length_at) {
  const std::uint64_t length = out.size() - length_at - 8;
  for (std::size_t i = 0; i < 8; ++i) out[length_at + i] = static_cast<std::byte>((length >> (8 * i)) & 0xFFu);
}
}  // namespace

McapWriter::McapWriter(ByteSink& sink, WriterOptions options)
    : sink_(sink), options_(std::move(options)), compressor_(options_.compression) {
  if (options_.chunk_size_bytes == 0) throw std::invalid_argument("MCAP chunk_size_bytes must be positive");
  const std::size_t chunk_capacity = options_.chunk_size_bytes + kChunkSlackBytes;
  const std::size_t max_entries = chunk_capacity / kSmallestMessageRecordBytes + 1;
  chunk_records_.reserve(chunk_capacity);
  if (options_.compression != Compression::none) compressed_.reserve(compressor_.bound(chunk_capacity));
  chunk_index_entries_.reserve(max_entries);
  // A MessageIndex costs 15 bytes plus 16 per entry; 64 channels' worth of headers fit.
  record_scratch_.reserve(max_entries * 16 + 64 * 15 + 128);

  std::vector<std::byte> header;
  put_bytes(header, kMagic);
  const std::size_t length_at = begin_record(header, Opcode::header);
  put_string(header, options_.profile);
  put_string(header, options_.library);
  end_record(header, length_at);
  emit(header);  // a failure sticks in error_: ok() and every later call report it
}

bool McapWriter::fail(std::string why) {
  if (error_.empty()) error_ = std::move(why);
  return false;
}

bool McapWriter::emit(std::span<const std::byte> bytes) {
  if (!error_.empty()) return false;
  if (!sink_.write(bytes.data(), bytes.size())) {
    const std::string why = sink_.error();
    // The sink's reason first: a file sink's names the file and the system's error.
    return fail((why.empty() ? std::string("the sink gave no reason") : why) + " (MCAP write of " +
                std::to_string(bytes.size()) + " bytes at offset " + std::to_string(offset_) + ")");
  }
  crc_state_ = crc32_update(crc_state_, bytes);
  offset_ += bytes.size();
  statistics_.bytes_written = offset_;
  return true;
}

void McapWriter::append_schema(std::vector<std::byte>& out, const Schema& schema) const {
  const std::size_t length_at = begin_record(out, Opcode::schema);
  put_u16(out, schema.id);
  put_string(out, schema.name);
  put_string(out, schema.encoding);
  put_u32(out, static_cast<std::uint32_t>(schema.data.size()));
  put_bytes(out, schema.data);
  end_record(out, length_at);
}

void McapWriter::append_channel(std::vector<std::byte>& out, const Channel& channel) const {
  const std::size_t length_at = begin_record(out, Opcode::channel);
  put_u16(out, channel.id);
  put_u16(out, channel.schema_id);
  put_string(out, channel.topic);
  put_string(out, channel.message_encoding);
  std::uint64_t map_bytes = 0;
  for (const auto& [key, value] : channel.metadata) map_bytes += 8 + key.size() + value.size();
  put_u32(out, static_cast<std::uint32_t>(map_bytes));
  for (const auto& [key, value] : channel.metadata) {
    put_string(out, key);
    put_string(out, value);
  }
  end_record(out, length_at);
}

std::uint16_t McapWriter::add_schema(std::string name, std::string encoding, std::span<const std::byte> data) {
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: more than 65535 schemas");
  }
  if (data.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("MCAP: schema " + name + " is longer than 4 GiB");
  }
  Schema schema{static_cast<std::uint16_t>(schemas_.size() + 1), std::move(name), std::move(encoding),
                std::vector<std::byte>(data.begin(), data.end())};
  append_schema(chunk_records_, schema);
  schemas_.push_back(std::move(schema));
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                                      std::map<std::string, std::string> metadata) {
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("MCAP channel " + topic + ": unknown schema id " + std::to_string(schema_id));
  }
  if (channels_.size() > std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: more than 65536 channels");
  }
  Channel channel{static_cast<std::uint16_t>(channels_.size()), schema_id, std::move(topic),
                  std::move(message_encoding), std::move(metadata)};
  append_channel(chunk_records_, channel);
  channels_.push_back(std::move(channel));
  return channels_.back().id;
}

bool McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, std::span<const std::byte> data) {
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument("MCAP write_message: unknown channel id " + std::to_string(channel_id));
  }
  if (!error_.empty()) return false;
  if (finished_) return fail("MCAP write_message after finish()");

  const std::uint64_t record_offset = chunk_records_.size();
  put_u8(chunk_records_, static_cast<std::uint8_t>(Opcode::message));
  put_u64(chunk_records_, kMessageFixedBytes + data.size());
  put_u16(chunk_records_, channel_id);
  put_u32(chunk_records_, sequence);
  put_u64(chunk_records_, log_time_ns);
  put_u64(chunk_records_, publish_time_ns);
  put_bytes(chunk_records_, data);
  chunk_index_entries_.push_back({channel_id, log_time_ns, record_offset});

  if (chunk_message_count_ == 0) {
    chunk_start_time_ns_ = log_time_ns;
    chunk_end_time_ns_ = log_time_ns;
  } else {
    chunk_start_time_ns_ = std::min(chunk_start_time_ns_, log_time_ns);
    chunk_end_time_ns_ = std::max(chunk_end_time_ns_, log_time_ns);
  }
  ++chunk_message_count_;
  Channel& channel = channels_[channel_id];
  ++channel.message_count;
  ++channel.messages_in_chunk;
  if (statistics_.message_count == 0) {
    statistics_.message_start_time_ns = log_time_ns;
    statistics_.message_end_time_ns = log_time_ns;
  } else {
    statistics_.message_start_time_ns = std::min(statistics_.message_start_time_ns, log_time_ns);
    statistics_.message_end_time_ns = std::max(statistics_.message_end_time_ns, log_time_ns);
  }
  ++statistics_.message_count;

  if (chunk_records_.size() >= options_.chunk_size_bytes) return flush_chunk();
  return true;
}

bool McapWriter::flush_chunk() {
  if (chunk_records_.empty()) return true;
  const std::uint32_t uncompressed_crc = crc32(chunk_records_);
  std::span<const std::byte> records = chunk_records_;
  if (options_.compression != Compression::none) {
    std::string why;
    if (!compressor_.compress(chunk_records_, compressed_, why)) return fail("MCAP chunk: " + why);
    records = compressed_;
  }
  const std::string_view compression = compression_name(options_.compression);

  record_scratch_.clear();
  const std::size_t length_at = begin_record(record_scratch_, Opcode::chunk);
  put_u64(record_scratch_, chunk_message_count_ > 0 ? chunk_start_time_ns_ : 0);
  put_u64(record_scratch_, chunk_message_count_ > 0 ? chunk_end_time_ns_ : 0);
  put_u64(record_scratch_, chunk_records_.size());
  put_u32(record_scratch_, uncompressed_crc);
  put_string(record_scratch_, compression);
  put_u64(record_scratch_, records.size());
  end_record(record_scratch_, length_at);
  // The content length covers the records too, which are emitted straight from their buffer.
  const std::uint64_t content_length = record_scratch_.size() - kRecordPrefixBytes + records.size();
  for (std::size_t i = 0; i < 8; ++i) {
    record_scratch_[length_at + i] = static_cast<std::byte>((content_length >> (8 * i)) & 0xFFu);
  }

  ChunkIndex index{};
  index.message_start_time_ns = chunk_message_count_ > 0 ? chunk_start_time_ns_ : 0;
  index.message_end_time_ns = chunk_message_count_ > 0 ? chunk_end_time_ns_ : 0;
  index.chunk_start_offset = offset_;
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_records_.size();
  if (!emit(record_scratch_) || !emit(records)) return false;
  index.chunk_length = offset_ - index.chunk_start_offset;

  // One MessageIndex per channel with messages here, entries in log-time order. std::sort works
  // in place (stable_sort would allocate); the offset makes every key unique.
  std::sort(chunk_index_entries_.begin(), chunk_index_entries_.end(), [](const IndexEntry& a, const IndexEntry& b) {
    if (a.channel_id != b.channel_id) return a.channel_id < b.channel_id;
    if (a.log_time_ns != b.log_time_ns) return a.log_time_ns < b.log_time_ns;
    return a.offset < b.offset;
  });
  record_scratch_.clear();
  const std::uint64_t indexes_start = offset_;
  index.message_index_offsets.reserve(channels_.size());
  for (std::size_t first = 0; first < chunk_index_entries_.size();) {
    const std::uint16_t channel_id = chunk_index_entries_[first].channel_id;
    std::size_t last = first;
    while (last < chunk_index_entries_.size() && chunk_index_entries_[last].channel_id == channel_id) ++last;
    index.message_index_offsets.emplace_back(channel_id, indexes_start + record_scratch_.size());
    const std::size_t index_length_at = begin_record(record_scratch_, Opcode::message_index);
    put_u16(record_scratch_, channel_id);
    put_u32(record_scratch_, static_cast<std::uint32_t>((last - first) * 16));
    for (std::size_t i = first; i < last; ++i) {
      put_u64(record_scratch_, chunk_index_entries_[i].log_time_ns);
      put_u64(record_scratch_, chunk_index_entries_[i].offset);
    }
    end_record(record_scratch_, index_length_at);
    first = last;
  }
  if (!emit(record_scratch_)) return false;
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;

  chunk_records_.clear();
  chunk_index_entries_.clear();
  chunk_message_count_ = 0;
  for (Channel& channel : channels_) channel.messages_in_chunk = 0;
  return true;
}

bool McapWriter::finish() {
  if (finished_) return finish_result_;
  finished_ = true;
  finish_result_ = false;
  if (!error_.empty() || !flush_chunk()) return false;

  std::vector<std::byte> out;
  const std::size_t data_end_at = begin_record(out, Opcode::data_end);
  put_u32(out, crc32_final(crc_state_));  // everything before the DataEnd record
  end_record(out, data_end_at);
  if (!emit(out)) return false;

  // The summary CRC runs from here through the Footer's summary_offset_start.
  crc_state_ = kCrc32Initial;
  const std::uint64_t summary_start = offset_;
  struct Group {
    Opcode opcode;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  out.clear();
  auto close_group = [&](Opcode opcode, std::size_t group_begin) {
    if (out.size() > group_begin) groups.push_back({opcode, summary_start + group_begin, out.size() - group_begin});
  };

  std::size_t group_begin = out.size();
  for (const Schema& schema : schemas_) append_schema(out, schema);
  close_group(Opcode::schema, group_begin);

  group_begin = out.size();
  for (const Channel& channel : channels_) append_channel(out, channel);
  close_group(Opcode::channel, group_begin);

  group_begin = out.size();
  const std::size_t statistics_at = begin_record(out, Opcode::statistics);
  put_u64(out, statistics_.message_count);
  put_u16(out, static_cast<std::uint16_t>(schemas_.size()));
  put_u32(out, static_cast<std::uint32_t>(channels_.size()));
  put_u32(out, 0);  // attachments
  put_u32(out, 0);  // metadata records
  put_u32(out, statistics_.chunk_count);
  put_u64(out, statistics_.message_start_time_ns);
  put_u64(out, statistics_.message_end_time_ns);
  put_u32(out, static_cast<std::uint32_t>(channels_.size() * 10));
  for (const Channel& channel : channels_) {
    put_u16(out, channel.id);
    put_u64(out, channel.message_count);
  }
  end_record(out, statistics_at);
  close_group(Opcode::statistics, group_begin);

  group_begin = out.size();
  for (const ChunkIndex& index : chunk_indexes_) {
    const std::size_t index_at = begin_record(out, Opcode::chunk_index);
    put_u64(out, index.message_start_time_ns);
    put_u64(out, index.message_end_time_ns);
    put_u64(out, index.chunk_start_offset);
    put_u64(out, index.chunk_length);
    put_u32(out, static_cast<std::uint32_t>(index.message_index_offsets.size() * 10));
    for (const auto& [channel_id, offset] : index.message_index_offsets) {
      put_u16(out, channel_id);
      put_u64(out, offset);
    }
    put_u64(out, index.message_index_length);
    put_string(out, compression_name(options_.compression));
    put_u64(out, index.compressed_size);
    put_u64(out, index.uncompressed_size);
    end_record(out, index_at);
  }
  close_group(Opcode::chunk_index, group_begin);
  if (!emit(out)) return false;

  const std::uint64_t summary_offset_start = offset_;
  out.clear();
  for (const Group& group : groups) {
    const std::size_t offset_at = begin_record(out, Opcode::summary_offset);
    put_u8(out, static_cast<std::uint8_t>(group.opcode));
    put_u64(out, group.start);
    put_u64(out, group.length);
    end_record(out, offset_at);
  }
  // The Footer's length is fixed; its CRC covers its own first two fields, so it is emitted in two parts.
  put_u8(out, static_cast<std::uint8_t>(Opcode::footer));
  put_u64(out, kFooterContentBytes);
  put_u64(out, summary_start);
  put_u64(out, summary_offset_start);
  if (!emit(out)) return false;
  out.clear();
  put_u32(out, crc32_final(crc_state_));
  put_bytes(out, kMagic);
  if (!emit(out)) return false;
  finish_result_ = true;
  return true;
}

}  // namespace exo::mcap
