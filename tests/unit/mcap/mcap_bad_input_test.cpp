// The reader refuses damaged and hostile files with an error naming the problem and its offset.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"
#include "mcap_test_support.h"

namespace exo::mcap {
namespace {

std::vector<std::byte> sample_file(Compression compression, std::size_t messages = 300) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 2048, .compression = compression});
  const std::uint16_t channel = writer.add_channel(writer.add_schema("s", "", {}), "/t", "");
  for (std::uint32_t i = 0; i < messages; ++i) {
    EXPECT_TRUE(writer.write_message(channel, i, 1000 + i, 1000 + i, test::payload_for(i, 64)));
  }
  EXPECT_TRUE(writer.finish());
  return sink.bytes();
}

/// Runs the reader fully (open + every message) and returns its error, or "" if it accepted.
std::string read_error(std::vector<std::byte> file, ReaderOptions options = {}) {
  try {
    const McapReader reader(std::move(file), options);
    reader.for_each_message([](const MessageView&) {});
  } catch (const McapFormatError& error) {
    return error.what();
  }
  return "";
}

void expect_error(const std::string& error, const std::string& part) {
  EXPECT_NE(error.find(part), std::string::npos) << "error \"" << error << "\" lacks \"" << part << "\"";
}

TEST(McapReaderBadInput, TheUndamagedSampleIsAccepted) {
  EXPECT_EQ(read_error(sample_file(Compression::none)), "");
}

TEST(McapReaderBadInput, AFlippedByteInTheDataSectionFailsItsCrc) {
  std::vector<std::byte> file = sample_file(Compression::none);
  file[500] ^= std::byte{0x01};
  const std::string error = read_error(file);
  expect_error(error, "data section CRC mismatch");
  expect_error(error, "offset " + std::to_string(test::data_end_offset(file)));
}

TEST(McapReaderBadInput, AFlippedByteInsideAChunkFailsTheChunkCrc) {
  for (const Compression compression : {Compression::none, Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    std::vector<std::byte> file = sample_file(compression);
    const McapReader intact(file);
    const ChunkIndexRecord chunk = intact.chunk_indexes().at(1);
    // The last byte of the chunk's records: message payload (none) or the compressed stream.
    const std::size_t target = chunk.chunk_start_offset + chunk.chunk_length - 1;
    file[target] ^= std::byte{0x10};
    test::fix_data_section_crc(file);
    const std::string error = read_error(file);
    EXPECT_NE(error, "") << compression_name(compression);
    expect_error(error, "offset " + std::to_string(chunk.chunk_start_offset));
    if (compression == Compression::none) expect_error(error, "chunk CRC mismatch");
  }
}

TEST(McapReaderBadInput, AFlippedByteInTheSummaryFailsTheSummaryCrc) {
  std::vector<std::byte> file = sample_file(Compression::none);
  const std::size_t summary_start = test::data_end_offset(file) + 13;
  file[summary_start + 20] ^= std::byte{0x40};
  expect_error(read_error(file), "summary CRC mismatch");
}

TEST(McapReaderBadInput, TruncatedFilesAreRefusedAtEveryLength) {
  const std::vector<std::byte> file = sample_file(Compression::zstd);
  ASSERT_EQ(read_error(file), "");
  for (std::size_t length = 0; length < file.size(); length += 1 + length / 50) {
    const std::vector<std::byte> truncated(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(length));
    EXPECT_NE(read_error(truncated), "") << "accepted a file cut to " << length << " of " << file.size() << " bytes";
  }
  expect_error(read_error(std::vector<std::byte>(file.begin(), file.end() - 1)), "does not end with the MCAP magic");
}

TEST(McapReaderBadInput, BadMagicIsRefused) {
  std::vector<std::byte> file = sample_file(Compression::none);
  file[1] = std::byte{'X'};
  expect_error(read_error(file), "does not start with the MCAP magic");
}

// A record declaring 2^60 content bytes: the reader compares the length with the bytes present
// before reading, so it reports the record instead of trying to allocate it (a vector of 2^60
// bytes would throw std::length_error or std::bad_alloc, which read_error() does not catch).
TEST(McapReaderBadInput, AHugeRecordLengthIsRefusedWithoutAllocating) {
  std::vector<std::byte> file = sample_file(Compression::none, 10);
  const McapReader intact(file);
  const std::size_t chunk_at = static_cast<std::size_t>(intact.chunk_offsets().at(0));
  const std::uint64_t huge = std::uint64_t{1} << 60;
  test::write_le(file, chunk_at + 1, huge, 8);
  test::fix_data_section_crc(file);
  const std::string error = read_error(file);
  expect_error(error, "declares " + std::to_string(huge) + " content bytes");
  expect_error(error, "offset " + std::to_string(chunk_at));
}

TEST(McapReaderBadInput, AHugeStringLengthIsRefused) {
  std::vector<std::byte> file = sample_file(Compression::none, 10);
  // The Header's profile length (right after magic + opcode + record length).
  test::write_le(file, 8 + 9, 0xFFFFFFF0u, 4);
  test::fix_data_section_crc(file);
  expect_error(read_error(file), "field profile needs 4294967280 bytes");
}

TEST(McapReaderBadInput, AHugeUncompressedChunkSizeIsRefusedWithoutAllocating) {
  for (const Compression compression : {Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    std::vector<std::byte> file = sample_file(compression, 10);
    const McapReader intact(file);
    const std::size_t chunk_at = static_cast<std::size_t>(intact.chunk_offsets().at(0));
    // Chunk content: message_start_time, message_end_time, then uncompressed_size.
    test::write_le(file, chunk_at + 9 + 16, std::uint64_t{1} << 60, 8);
    test::fix_data_section_crc(file);
    // The ChunkIndex still names the true size: the structure check catches that first.
    expect_error(read_error(file), "disagrees with its ChunkIndex");
  }
}

// Without a ChunkIndex to contradict it (the summary cut off), the frame's own content size does.
TEST(McapReaderBadInput, AnInflatedChunkSizeIsCaughtByTheFrameBeforeAllocating) {
  for (const Compression compression : {Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    std::vector<std::byte> file = sample_file(compression, 10);
    const std::size_t data_end = test::data_end_offset(file);
    // Keep Header, Chunk, MessageIndex and DataEnd; then an empty-summary Footer and the magic.
    file.resize(data_end + 13);
    const std::size_t chunk_at = 8 + 9 + 4 + 5;  // magic, Header with profile "" and library "t"
    ASSERT_EQ(file[chunk_at + 0], std::byte{0x06});
    test::write_le(file, chunk_at + 9 + 16, 500'000'000, 8);  // uncompressed_size: 500 MB
    test::write_le(file, data_end + 9, crc32(std::span<const std::byte>(file).first(data_end)), 4);
    const std::size_t footer = file.size();
    file.resize(footer + kFooterAndMagicBytes);
    test::write_le(file, footer, 0x02, 1);
    test::write_le(file, footer + 1, 20, 8);
    std::copy(kMagic.begin(), kMagic.end(), file.end() - 8);
    const std::string error = read_error(file);
    expect_error(error, "offset " + std::to_string(chunk_at));
    expect_error(error, compression == Compression::zstd ? "the zstd frame holds" : "cannot hold the 500000000 bytes");
  }
}

TEST(McapReaderBadInput, AChunkLargerThanTheReaderLimitIsRefused) {
  const std::vector<std::byte> file = sample_file(Compression::zstd, 10);
  if (!compression_available(Compression::zstd)) GTEST_SKIP() << "built without zstd";
  expect_error(read_error(file, {.max_chunk_uncompressed_bytes = 100}), "more than the reader's limit of 100");
}

TEST(McapReaderBadInput, AChunkIndexPointingNowhereIsRefused) {
  std::vector<std::byte> file = sample_file(Compression::none);
  const McapReader intact(file);
  // Find the first ChunkIndex record in the summary and move its chunk_start_offset by one.
  const SummaryOffsetRecord* group = nullptr;
  for (const SummaryOffsetRecord& offset : intact.summary_offsets()) {
    if (offset.group_opcode == 0x08) group = &offset;
  }
  ASSERT_NE(group, nullptr);
  const std::size_t field = static_cast<std::size_t>(group->group_start) + 9 + 16;
  test::write_le(file, field, test::read_u64(file, field) + 1, 8);
  // Re-seal the summary CRC so only the index check can object.
  const std::size_t footer = file.size() - kFooterAndMagicBytes;
  const std::size_t summary_start = static_cast<std::size_t>(test::read_u64(file, footer + 9));
  test::write_le(file, footer + 25,
                 crc32(std::span<const std::byte>(file).subspan(summary_start, footer + 25 - summary_start)), 4);
  expect_error(read_error(file), "there is no Chunk record here");
}

TEST(McapReaderBadInput, AMessageIndexEntryNamingNoMessageIsRefused) {
  std::vector<std::byte> file = sample_file(Compression::none);
  const McapReader intact(file);
  const ChunkIndexRecord& chunk = intact.chunk_indexes().at(2);
  const std::size_t message_index = static_cast<std::size_t>(chunk.message_index_offsets.begin()->second);
  // The first entry's offset: after the prefix, channel_id, array length and the entry's log time.
  const std::size_t entry_offset = message_index + 9 + 2 + 4 + 8;
  test::write_le(file, entry_offset, test::read_u64(file, entry_offset) + 1, 8);
  test::fix_data_section_crc(file);
  const std::string error = read_error(file);
  expect_error(error, "names no message of channel");
  expect_error(error, "in the chunk at offset " + std::to_string(chunk.chunk_start_offset));
}

TEST(McapReaderBadInput, EverySingleByteFlipIsRefused) {
  for (const Compression compression : {Compression::none, Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    const std::vector<std::byte> intact = sample_file(compression, 40);
    for (std::size_t at = 0; at < intact.size(); ++at) {
      std::vector<std::byte> file = intact;
      file[at] ^= std::byte{0x01};
      EXPECT_NE(read_error(file), "") << compression_name(compression) << ": a flip at " << at << " was accepted";
    }
  }
}

// With the CRCs re-sealed after the flip, the parser itself meets the damage: it may accept a
// flip in a payload byte, but must refuse the rest with McapFormatError (read_error() lets any
// other exception, and of course a crash, fail the test).
TEST(McapReaderBadInput, FlipsBehindValidCrcsNeverCrashTheParser) {
  for (const Compression compression : {Compression::none, Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    const std::vector<std::byte> intact = sample_file(compression, 40);
    const std::size_t data_end = test::data_end_offset(intact);
    const std::size_t summary_start = data_end + 13;
    const std::size_t footer = intact.size() - kFooterAndMagicBytes;
    std::size_t refused = 0;
    for (std::size_t at = kMagic.size(); at < footer; ++at) {
      if (at >= data_end && at < summary_start) continue;  // the DataEnd record holds the data CRC
      for (const std::byte mask : {std::byte{0x01}, std::byte{0x80}}) {
        std::vector<std::byte> file = intact;
        file[at] ^= mask;
        test::write_le(file, data_end + 9, crc32(std::span<const std::byte>(file).first(data_end)), 4);
        test::write_le(file, footer + 25,
                       crc32(std::span<const std::byte>(file).subspan(summary_start, footer + 25 - summary_start)), 4);
        if (!read_error(file).empty()) ++refused;
      }
    }
    EXPECT_GT(refused, 0u) << compression_name(compression);
  }
}

TEST(McapReaderBadInput, AnUnreadableFileNamesItself) {
  try {
    (void)McapReader::open_file("/nonexistent-folder/x.mcap");
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent-folder/x.mcap"), std::string::npos);
  }
}

}  // namespace
}  // namespace exo::mcap
