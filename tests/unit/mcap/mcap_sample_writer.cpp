// exo-mcap-sample-writer: writes an MCAP file of 3 channels (10 000 messages by default) and a
// JSON expectation beside it, for an independent reader (tests/live/mcap/validate.mjs) to check.
// Usage: exo-mcap-sample-writer OUTPUT.mcap EXPECTATION.json none|zstd|lz4 [MESSAGES [CHUNK_BYTES]]
// Payload byte j of message i is (i*131 + j*17 + (j*j >> 5)) & 255, its length 24 + (i*53) % 1200,
// so the validator regenerates every byte instead of the JSON carrying them.

#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mcap/mcap_writer.h"

namespace {

std::vector<std::byte> payload(std::uint64_t i) {
  std::vector<std::byte> bytes(24 + (i * 53) % 1200);
  for (std::uint64_t j = 0; j < bytes.size(); ++j) {
    bytes[j] = static_cast<std::byte>((i * 131 + j * 17 + ((j * j) >> 5)) & 0xFFu);
  }
  return bytes;
}

int run(int argc, char** argv) {
  using namespace exo::mcap;
  if (argc < 4 || argc > 6) {
    std::fprintf(stderr, "usage: %s OUTPUT.mcap EXPECTATION.json none|zstd|lz4 [MESSAGES [CHUNK_BYTES]]\n", argv[0]);
    return 2;
  }
  const std::string compression_text = argv[3];
  const auto compression = compression_from_name(compression_text == "none" ? "" : compression_text);
  if (!compression) {
    std::fprintf(stderr, "unknown compression '%s' (none, zstd or lz4)\n", argv[3]);
    return 2;
  }
  const std::uint64_t message_count = argc > 4 ? std::stoull(argv[4]) : 10'000;
  WriterOptions options;
  options.library = "exo-mcap-sample-writer";
  options.compression = *compression;
  options.chunk_size_bytes = argc > 5 ? std::stoull(argv[5]) : 256 * 1024;  // several chunks

  struct ChannelSpec {
    const char* topic;
    const char* schema_name;
    const char* schema_encoding;
    const char* schema_text;
    const char* message_encoding;
  };
  const ChannelSpec specs[] = {
      {"/exo/sample_log", "exo.SampleLog", "jsonschema", R"({"type":"object"})", "json"},
      {"/exo/command", "exo.Command", "", "", "cdr"},
      {"/exo/event", "", "", "", "text"},
  };

  FileByteSink sink(argv[1]);
  McapWriter writer(sink, options);
  nlohmann::json expectation;
  expectation["compression"] = std::string(compression_name(*compression));
  expectation["library"] = options.library;
  expectation["profile"] = options.profile;
  std::vector<std::uint16_t> channel_ids;
  for (const ChannelSpec& spec : specs) {
    std::uint16_t schema_id = 0;
    if (spec.schema_name[0] != 0) {
      const std::string text = spec.schema_text;
      schema_id = writer.add_schema(spec.schema_name, spec.schema_encoding,
                                    {reinterpret_cast<const std::byte*>(text.data()), text.size()});
    }
    channel_ids.push_back(writer.add_channel(schema_id, spec.topic, spec.message_encoding, {{"source", "exo"}}));
    expectation["channels"].push_back({{"id", channel_ids.back()},
                                       {"topic", spec.topic},
                                       {"message_encoding", spec.message_encoding},
                                       {"schema_id", schema_id},
                                       {"schema_name", spec.schema_name},
                                       {"schema_encoding", spec.schema_encoding},
                                       {"schema_data", spec.schema_text},
                                       {"metadata", {{"source", "exo"}}},
                                       {"count", 0}});
  }

  nlohmann::json channel_of = nlohmann::json::array();
  nlohmann::json sequence_of = nlohmann::json::array();
  nlohmann::json log_time_of = nlohmann::json::array();
  nlohmann::json publish_time_of = nlohmann::json::array();
  for (std::uint64_t i = 0; i < message_count; ++i) {
    // Mostly the 1 kHz sample log, some commands, few events; times past 2^53 ns (BigInt in JS).
    const std::size_t which = i % 10 == 9 ? 2 : (i % 3 == 1 ? 1 : 0);
    const std::uint64_t log_time = 1'700'000'000'000'000'000ull + i * 1'000'000ull + (i % 5) * 7;
    const std::uint64_t publish_time = log_time - (i % 7) * 1000;
    const std::vector<std::byte> data = payload(i);
    if (!writer.write_message(channel_ids[which], static_cast<std::uint32_t>(i), log_time, publish_time, data)) {
      std::fprintf(stderr, "%s\n", writer.error().c_str());
      return 1;
    }
    channel_of.push_back(channel_ids[which]);
    sequence_of.push_back(i);
    log_time_of.push_back(std::to_string(log_time));
    publish_time_of.push_back(std::to_string(publish_time));
    expectation["channels"][which]["count"] = expectation["channels"][which]["count"].get<std::uint64_t>() + 1;
  }
  if (!writer.finish() || !sink.close()) {
    std::fprintf(stderr, "%s\n", writer.ok() ? sink.error().c_str() : writer.error().c_str());
    return 1;
  }
  expectation["message_count"] = message_count;
  expectation["chunk_count"] = writer.statistics().chunk_count;
  expectation["file_size"] = writer.statistics().bytes_written;
  expectation["messages"] = {{"channel", channel_of},
                             {"sequence", sequence_of},
                             {"log_time", log_time_of},
                             {"publish_time", publish_time_of}};
  std::ofstream out(argv[2]);
  out << expectation.dump() << '\n';
  if (!out.flush()) {
    std::fprintf(stderr, "cannot write %s\n", argv[2]);
    return 1;
  }
  std::printf("wrote %s: %llu messages, %u chunks, %llu bytes (%s)\n", argv[1],
              static_cast<unsigned long long>(message_count), writer.statistics().chunk_count,
              static_cast<unsigned long long>(writer.statistics().bytes_written), compression_text.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "exo-mcap-sample-writer: %s\n", error.what());
    return 1;
  }
}
