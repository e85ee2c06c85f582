// The exact bytes of the smallest file the writer makes, against the layout worked out by hand
// from the format's record tables (offsets in the comments).

#include <gtest/gtest.h>

#include <vector>

#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"
#include "mcap_test_support.h"

namespace exo::mcap {
namespace {

class Bytes {
 public:
  Bytes& u8(std::uint8_t v) { return le(v, 1); }
  Bytes& u16(std::uint16_t v) { return le(v, 2); }
  Bytes& u32(std::uint32_t v) { return le(v, 4); }
  Bytes& u64(std::uint64_t v) { return le(v, 8); }
  Bytes& text(const char* s) {
    for (; *s != 0; ++s) bytes.push_back(static_cast<std::byte>(*s));
    return *this;
  }
  Bytes& le(std::uint64_t v, int width) {
    for (int i = 0; i < width; ++i) bytes.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xFFu));
    return *this;
  }
  std::uint32_t crc(std::size_t from, std::size_t to) const {
    return crc32(std::span<const std::byte>(bytes).subspan(from, to - from));
  }
  std::vector<std::byte> bytes;
};

TEST(McapLayout, AnEmptyFileHasTheHandComputedBytes) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "p", .library = "lib", .chunk_size_bytes = 1024, .compression = Compression::none});
  ASSERT_TRUE(writer.finish());

  Bytes e;
  e.u8(0x89).text("MCAP0\r\n");                          //   0: magic
  e.u8(0x01).u64(12).u32(1).text("p").u32(3).text("lib");  //   8: Header, 9 + 4+1 + 4+3 = 21 bytes
  ASSERT_EQ(e.bytes.size(), 29u);
  const std::uint32_t data_crc = e.crc(0, 29);
  e.u8(0x0F).u64(4).u32(data_crc);                        //  29: DataEnd, 13 bytes
  ASSERT_EQ(e.bytes.size(), 42u);
  // 42: Statistics: 8+2+4+4+4+4+8+8 fixed + 4 (empty channel_message_counts) = 46; all zero.
  e.u8(0x0B).u64(46).u64(0).u16(0).u32(0).u32(0).u32(0).u32(0).u64(0).u64(0).u32(0);
  ASSERT_EQ(e.bytes.size(), 97u);
  e.u8(0x0E).u64(17).u8(0x0B).u64(42).u64(55);           //  97: SummaryOffset of the Statistics group
  ASSERT_EQ(e.bytes.size(), 123u);
  e.u8(0x02).u64(20).u64(42).u64(97);                     // 123: Footer: summary_start, summary_offset_start
  e.u32(e.crc(42, 148));                                  //      summary_crc over 42 .. 148
  e.u8(0x89).text("MCAP0\r\n");                           // 152: trailing magic
  ASSERT_EQ(e.bytes.size(), 160u);

  EXPECT_EQ(sink.bytes(), e.bytes);
  const McapReader reader(sink.bytes());
  EXPECT_EQ(reader.profile(), "p");
  EXPECT_EQ(reader.library(), "lib");
  EXPECT_EQ(reader.footer().summary_start, 42u);
  EXPECT_EQ(reader.footer().summary_offset_start, 97u);
}

TEST(McapLayout, OneMessageMakesOneChunkAndOneMessageIndex) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "", .chunk_size_bytes = 1024, .compression = Compression::none});
  const std::uint16_t channel = writer.add_channel(0, "/a", "");
  const std::byte payload[] = {std::byte{0xAB}, std::byte{0xCD}};
  ASSERT_TRUE(writer.write_message(channel, 7, 100, 90, payload));
  ASSERT_TRUE(writer.finish());

  Bytes records;  // the chunk's uncompressed records
  records.u8(0x04).u64(2 + 2 + 4 + 2 + 4 + 4).u16(0).u16(0).u32(2).text("/a").u32(0).u32(0);  // Channel, 27 bytes
  records.u8(0x05).u64(22 + 2).u16(0).u32(7).u64(100).u64(90).u8(0xAB).u8(0xCD);             // Message at 27
  ASSERT_EQ(records.bytes.size(), 27u + 33u);

  Bytes e;
  e.u8(0x89).text("MCAP0\r\n");
  e.u8(0x01).u64(8).u32(0).u32(0);  // 8: Header with empty strings, 17 bytes
  ASSERT_EQ(e.bytes.size(), 25u);
  // 25: Chunk: start, end, uncompressed size, CRC, compression "", records length, records.
  e.u8(0x06).u64(8 + 8 + 8 + 4 + 4 + 8 + 60).u64(100).u64(100).u64(60).u32(records.crc(0, 60)).u32(0).u64(60);
  e.bytes.insert(e.bytes.end(), records.bytes.begin(), records.bytes.end());
  ASSERT_EQ(e.bytes.size(), 25u + 9u + 40u + 60u);
  e.u8(0x07).u64(2 + 4 + 16).u16(0).u32(16).u64(100).u64(27);  // 134: MessageIndex, 31 bytes
  const std::size_t data_end = e.bytes.size();
  ASSERT_EQ(data_end, 165u);

  const std::vector<std::byte>& got = sink.bytes();
  ASSERT_GE(got.size(), data_end);
  EXPECT_EQ(std::vector<std::byte>(got.begin(), got.begin() + static_cast<std::ptrdiff_t>(data_end)), e.bytes);

  const McapReader reader(got);
  ASSERT_EQ(reader.chunk_indexes().size(), 1u);
  const ChunkIndexRecord& index = reader.chunk_indexes()[0];
  EXPECT_EQ(index.chunk_start_offset, 25u);
  EXPECT_EQ(index.chunk_length, 109u);
  EXPECT_EQ(index.message_index_offsets, (std::map<std::uint16_t, std::uint64_t>{{0, 134}}));
  EXPECT_EQ(index.message_index_length, 31u);
  EXPECT_EQ(index.uncompressed_size, 60u);
  EXPECT_EQ(reader.statistics().channel_message_counts, (std::map<std::uint16_t, std::uint64_t>{{0, 1}}));
}

}  // namespace
}  // namespace exo::mcap
