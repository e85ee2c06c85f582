// Writer -> reader round trips for every compression: messages, statistics and indexes exact.

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "allocation_guard.h"
#include "mcap/mcap_reader.h"
#include "mcap/mcap_writer.h"
#include "mcap_test_support.h"

namespace exo::mcap {
namespace {

struct Sent {
  std::uint16_t channel_id;
  std::uint32_t sequence;
  std::uint64_t log_time_ns;
  std::uint64_t publish_time_ns;
  std::vector<std::byte> data;
};

class McapRoundTrip : public ::testing::TestWithParam<Compression> {
 protected:
  void SetUp() override {
    if (!compression_available(GetParam())) {
      GTEST_SKIP() << "built without " << compression_name(GetParam());
    }
  }
};

std::string name_of(const ::testing::TestParamInfo<Compression>& info) {
  return info.param == Compression::none ? std::string("none") : std::string(compression_name(info.param));
}

TEST_P(McapRoundTrip, EveryMessageStatisticAndIndexComesBackExactly) {
  MemoryByteSink sink;
  WriterOptions options;
  options.profile = "";
  options.library = "exo-test";
  options.chunk_size_bytes = 4096;  // many chunks
  options.compression = GetParam();
  McapWriter writer(sink, options);
  const std::vector<std::byte> schema_text = test::payload_for(99, 40);
  const std::uint16_t schema_a = writer.add_schema("exo.SampleLog", "jsonschema", schema_text);
  const std::uint16_t schema_b = writer.add_schema("exo.Command", "", {});
  const std::uint16_t ch0 = writer.add_channel(schema_a, "/exo/sample_log", "json", {{"unit", "SI"}, {"rate_hz", "1000"}});
  const std::uint16_t ch1 = writer.add_channel(schema_b, "/exo/command", "cdr");
  const std::uint16_t ch2 = writer.add_channel(0, "/exo/raw", "");

  std::vector<Sent> sent;
  std::map<std::uint16_t, std::uint64_t> per_channel;
  const std::uint16_t channels[] = {ch0, ch1, ch2};
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const std::uint16_t channel = channels[i % 3 == 2 && i % 7 == 0 ? 2 : i % 2];
    const std::uint64_t log_time = 1'000'000'000ull + i * 1'000'000ull;
    Sent message{channel, i, log_time, log_time - 1234, test::payload_for(i, 1 + (i * 37) % 700)};
    ASSERT_TRUE(writer.write_message(message.channel_id, message.sequence, message.log_time_ns,
                                     message.publish_time_ns, message.data))
        << writer.error();
    ++per_channel[channel];
    sent.push_back(std::move(message));
  }
  ASSERT_TRUE(writer.finish()) << writer.error();
  EXPECT_TRUE(writer.finish()) << "finish() is idempotent";

  const McapReader reader(sink.bytes());
  EXPECT_EQ(reader.library(), "exo-test");
  EXPECT_NE(reader.data_section_crc(), 0u);
  EXPECT_NE(reader.footer().summary_crc, 0u);

  std::vector<Sent> received;
  reader.for_each_message([&](const MessageView& m) {
    received.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns,
                        std::vector<std::byte>(m.data.begin(), m.data.end())});
  });
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(received[i].channel_id, sent[i].channel_id) << i;
    EXPECT_EQ(received[i].sequence, sent[i].sequence) << i;
    EXPECT_EQ(received[i].log_time_ns, sent[i].log_time_ns) << i;
    EXPECT_EQ(received[i].publish_time_ns, sent[i].publish_time_ns) << i;
    ASSERT_EQ(received[i].data, sent[i].data) << i;
  }

  ASSERT_TRUE(reader.has_statistics());
  const StatisticsRecord& stats = reader.statistics();
  EXPECT_EQ(stats.message_count, sent.size());
  EXPECT_EQ(stats.schema_count, 2);
  EXPECT_EQ(stats.channel_count, 3u);
  EXPECT_EQ(stats.message_start_time_ns, sent.front().log_time_ns);
  EXPECT_EQ(stats.message_end_time_ns, sent.back().log_time_ns);
  EXPECT_EQ(stats.channel_message_counts, per_channel);
  EXPECT_GT(stats.chunk_count, 10u);
  EXPECT_EQ(stats.chunk_count, writer.statistics().chunk_count);
  EXPECT_EQ(reader.chunk_indexes().size(), stats.chunk_count);
  EXPECT_EQ(reader.chunk_offsets().size(), stats.chunk_count);

  ASSERT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.schemas().at(schema_a).name, "exo.SampleLog");
  EXPECT_EQ(reader.schemas().at(schema_a).data, schema_text);
  ASSERT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.channels().at(ch0).topic, "/exo/sample_log");
  EXPECT_EQ(reader.channels().at(ch0).metadata.at("rate_hz"), "1000");
  EXPECT_EQ(reader.channels().at(ch1).schema_id, schema_b);
  EXPECT_EQ(reader.channels().at(ch2).schema_id, 0);

  // Chunk indexes: contiguous times, the messages of each chunk indexed per channel.
  std::uint64_t indexed_messages = 0;
  std::uint64_t previous_end = 0;
  for (const ChunkIndexRecord& index : reader.chunk_indexes()) {
    EXPECT_EQ(index.compression, compression_name(GetParam()));
    EXPECT_LE(index.message_start_time_ns, index.message_end_time_ns);
    EXPECT_GE(index.message_start_time_ns, previous_end);
    previous_end = index.message_end_time_ns;
    EXPECT_FALSE(index.message_index_offsets.empty());
    indexed_messages += (index.message_index_length - 15 * index.message_index_offsets.size()) / 16;
    if (GetParam() == Compression::none) {
      EXPECT_EQ(index.compressed_size, index.uncompressed_size);
    }
  }
  EXPECT_EQ(indexed_messages, sent.size());
  // The summary offsets name each group once: schema, channel, statistics, chunk index.
  std::vector<std::uint8_t> groups;
  for (const SummaryOffsetRecord& offset : reader.summary_offsets()) groups.push_back(offset.group_opcode);
  EXPECT_EQ(groups, (std::vector<std::uint8_t>{0x03, 0x04, 0x0B, 0x08}));
}

TEST_P(McapRoundTrip, MessagesWithinAChunkComeBackInLogTimeOrder) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1 << 20, .compression = GetParam()});
  const std::uint16_t channel = writer.add_channel(0, "/t", "");
  const std::uint64_t times[] = {50, 10, 40, 10, 30};
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_TRUE(writer.write_message(channel, i, times[i], times[i], {}));
  ASSERT_TRUE(writer.finish());
  const McapReader reader(sink.bytes());
  std::vector<std::uint32_t> sequences;
  reader.for_each_message([&](const MessageView& m) { sequences.push_back(m.sequence); });
  EXPECT_EQ(sequences, (std::vector<std::uint32_t>{1, 3, 4, 2, 0}));
  EXPECT_EQ(reader.statistics().message_start_time_ns, 10u);
  EXPECT_EQ(reader.statistics().message_end_time_ns, 50u);
  ASSERT_EQ(reader.chunk_indexes().size(), 1u);
  EXPECT_EQ(reader.chunk_indexes()[0].message_start_time_ns, 10u);
  EXPECT_EQ(reader.chunk_indexes()[0].message_end_time_ns, 50u);
}

TEST_P(McapRoundTrip, AFileWithoutMessagesIsValid) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1024, .compression = GetParam()});
  writer.add_channel(writer.add_schema("s", "", {}), "/empty", "");
  ASSERT_TRUE(writer.finish());
  const McapReader reader(sink.bytes());
  int count = 0;
  reader.for_each_message([&](const MessageView&) { ++count; });
  EXPECT_EQ(count, 0);
  EXPECT_EQ(reader.statistics().message_count, 0u);
  EXPECT_EQ(reader.statistics().message_start_time_ns, 0u);
  EXPECT_EQ(reader.channels().size(), 1u);
}

TEST_P(McapRoundTrip, WritingWithinAChunkAllocatesNothing) {
  MemoryByteSink sink;
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1 << 20, .compression = GetParam()});
  const std::uint16_t channel = writer.add_channel(0, "/exo/sample_log", "");
  const std::vector<std::byte> payload = test::payload_for(1, 1200);
  std::size_t allocations = 0;
  {
    testing::AllocationGuard guard;
    for (std::uint32_t i = 0; i < 800; ++i) {  // 800 x 1.2 kB stays inside one 1 MiB chunk
      if (!writer.write_message(channel, i, i, i, payload)) break;
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(writer.statistics().message_count, 800u);
  EXPECT_EQ(writer.statistics().chunk_count, 0u) << "the chunk must still be open for this test to mean anything";
  ASSERT_TRUE(writer.finish()) << writer.error();
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::none, Compression::zstd, Compression::lz4), name_of);

TEST(McapWriter, CompressedChunksAreSmallerForRepetitiveData) {
  for (const Compression compression : {Compression::zstd, Compression::lz4}) {
    if (!compression_available(compression)) continue;
    MemoryByteSink sink;
    McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1 << 16, .compression = compression});
    const std::uint16_t channel = writer.add_channel(0, "/t", "");
    const std::vector<std::byte> zeros(1000);
    for (std::uint32_t i = 0; i < 200; ++i) ASSERT_TRUE(writer.write_message(channel, i, i, i, zeros));
    ASSERT_TRUE(writer.finish());
    const McapReader reader(sink.bytes());
    for (const ChunkIndexRecord& index : reader.chunk_indexes()) {
      EXPECT_LT(index.compressed_size * 4, index.uncompressed_size) << compression_name(compression);
    }
  }
}

TEST(McapWriter, AFailedSinkWriteIsReportedAndSticks) {
  MemoryByteSink sink(20'000);
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 4096, .compression = Compression::none});
  const std::uint16_t channel = writer.add_channel(0, "/t", "");
  const std::vector<std::byte> payload = test::payload_for(2, 500);
  std::uint32_t accepted = 0;
  for (std::uint32_t i = 0; i < 200; ++i) {
    if (!writer.write_message(channel, i, i, i, payload)) break;
    ++accepted;
  }
  EXPECT_LT(accepted, 200u);
  EXPECT_FALSE(writer.ok());
  EXPECT_NE(writer.error().find("memory sink refuses writes"), std::string::npos) << writer.error();
  EXPECT_NE(writer.error().find("at offset"), std::string::npos) << writer.error();
  const std::size_t written = sink.bytes().size();
  EXPECT_FALSE(writer.write_message(channel, 999, 999, 999, payload));
  EXPECT_FALSE(writer.finish());
  EXPECT_EQ(sink.bytes().size(), written) << "nothing is written after the first failure";
}

TEST(McapWriter, UnknownIdsAreRefused) {
  MemoryByteSink sink;
  McapWriter writer(sink, {});
  EXPECT_THROW(writer.add_channel(3, "/t", ""), std::invalid_argument);
  EXPECT_THROW(writer.write_message(0, 0, 0, 0, {}), std::invalid_argument);
}

TEST(FileByteSink, AFileThatCannotBeCreatedNamesItself) {
  try {
    FileByteSink sink("/nonexistent-folder/run.mcap");
    ADD_FAILURE() << "expected std::runtime_error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent-folder/run.mcap"), std::string::npos) << error.what();
  }
}

TEST(FileByteSink, AFileRoundTripsThroughTheReader) {
  const std::string path = ::testing::TempDir() + "/exo_mcap_file_sink_test.mcap";
  {
    FileByteSink sink(path);
    McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1024, .compression = Compression::none});
    const std::uint16_t channel = writer.add_channel(0, "/t", "");
    for (std::uint32_t i = 0; i < 100; ++i) ASSERT_TRUE(writer.write_message(channel, i, i, i, test::payload_for(i, 100)));
    ASSERT_TRUE(writer.finish()) << writer.error();
    ASSERT_TRUE(sink.close()) << sink.error();
  }
  const McapReader reader = McapReader::open_file(path);
  EXPECT_EQ(reader.statistics().message_count, 100u);
  std::remove(path.c_str());
}

TEST(FileByteSink, AFullDiskIsAnErrorNamingTheFile) {
  FileByteSink sink("/dev/full");
  McapWriter writer(sink, {.profile = "", .library = "t", .chunk_size_bytes = 1024, .compression = Compression::none});
  const std::uint16_t channel = writer.add_channel(0, "/t", "");
  bool failed = false;
  // stdio buffers; a write fails once its buffer is flushed to /dev/full.
  for (std::uint32_t i = 0; i < 1000 && !failed; ++i) failed = !writer.write_message(channel, i, i, i, test::payload_for(i, 500));
  if (!failed) failed = !writer.finish() || !sink.close();
  EXPECT_TRUE(failed);
  const std::string why = writer.ok() ? sink.error() : writer.error();
  EXPECT_NE(why.find("/dev/full"), std::string::npos) << why;
}

}  // namespace
}  // namespace exo::mcap
