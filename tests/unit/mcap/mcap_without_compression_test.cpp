// exo_mcap as it builds on a machine without libzstd-dev and liblz4-dev (the same sources, no
// EXO_MCAP_HAVE_* definitions): asking for zstd or lz4 is a clear error, never a silent fallback.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"

namespace exo::mcap {
namespace {

TEST(McapWithoutCompressionLibraries, OnlyUncompressedChunksAreAvailable) {
  EXPECT_TRUE(compression_available(Compression::none));
  EXPECT_FALSE(compression_available(Compression::zstd));
  EXPECT_FALSE(compression_available(Compression::lz4));
}

TEST(McapWithoutCompressionLibraries, AWriterAskedForZstdOrLz4Refuses) {
  for (const Compression compression : {Compression::zstd, Compression::lz4}) {
    MemoryByteSink sink;
    try {
      McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1024, .compression = compression});
      ADD_FAILURE() << "expected std::invalid_argument for " << compression_name(compression);
    } catch (const std::invalid_argument& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("\"" + std::string(compression_name(compression)) + "\" is not available"), std::string::npos)
          << what;
      EXPECT_NE(what.find("lib" + std::string(compression_name(compression))), std::string::npos) << what;
    }
    EXPECT_TRUE(sink.bytes().empty()) << "nothing is written before the refusal";
  }
}

TEST(McapWithoutCompressionLibraries, UncompressedFilesStillRoundTrip) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 256, .compression = Compression::none});
  const std::uint16_t channel = writer.add_channel(0, "/t", "");
  const std::vector<std::byte> payload(100, std::byte{7});
  for (std::uint32_t i = 0; i < 20; ++i) ASSERT_TRUE(writer.write_message(channel, i, i, i, payload));
  ASSERT_TRUE(writer.finish());
  const McapReader reader(sink.bytes());
  int count = 0;
  reader.for_each_message([&](const MessageView&) { ++count; });
  EXPECT_EQ(count, 20);
}

TEST(McapWithoutCompressionLibraries, AZstdChunkIsAClearReadError) {
  std::vector<std::byte> file;
  auto le = [&](std::uint64_t value, int width) {
    for (int i = 0; i < width; ++i) file.push_back(static_cast<std::byte>((value >> (8 * i)) & 0xFFu));
  };
  auto magic = [&] {
    for (const std::byte b : kMagic) file.push_back(b);
  };
  magic();
  le(0x01, 1), le(8, 8), le(0, 4), le(0, 4);                      // Header, empty strings
  le(0x06, 1), le(8 + 8 + 8 + 4 + 8 + 8 + 10, 8);                 // Chunk
  le(0, 8), le(0, 8), le(60, 8), le(0, 4);                        //   times, uncompressed size, no CRC
  le(4, 4), file.insert(file.end(), {std::byte{'z'}, std::byte{'s'}, std::byte{'t'}, std::byte{'d'}});
  le(10, 8), file.insert(file.end(), 10, std::byte{0x55});         //   10 bytes of "compressed" records
  le(0x0F, 1), le(4, 8), le(0, 4);                                // DataEnd without CRC
  le(0x02, 1), le(20, 8), le(0, 8), le(0, 8), le(0, 4);           // Footer: no summary
  magic();

  const McapReader reader(file);
  try {
    reader.for_each_message([](const MessageView&) {});
    ADD_FAILURE() << "expected McapFormatError";
  } catch (const McapFormatError& error) {
    EXPECT_NE(std::string(error.what()).find("\"zstd\" is not available"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace exo::mcap
