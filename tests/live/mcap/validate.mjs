// Checks an exo MCAP file with the reference TypeScript implementation (@mcap/core):
//   node validate.mjs FILE.mcap EXPECTATION.json
// The expectation is what exo-mcap-sample-writer was told to write. The indexed reader
// (McapIndexedReader over a file handle) checks the footer, summary CRC, statistics, schemas,
// channels and chunk indexes and reads every message with chunk CRCs validated; the data section
// CRC is recomputed here; the streaming reader (McapStreamReader) then parses the whole file.
// Exit 0 if everything matches, 1 with the first mismatches printed, 2 on usage errors.

import { open, readFile } from "node:fs/promises";
import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";

const [file, expectationPath] = process.argv.slice(2);
if (!file || !expectationPath) {
  console.error("usage: node validate.mjs FILE.mcap EXPECTATION.json");
  process.exit(2);
}
const expected = JSON.parse(await readFile(expectationPath, "utf8"));
const failures = [];
function check(condition, what) {
  if (!condition) failures.push(what);
}
function same(actual, wanted, what) {
  check(actual === wanted, `${what}: got ${actual}, expected ${wanted}`);
}

// Payload byte j of message i, exactly as exo-mcap-sample-writer makes it.
function payloadMatches(i, data) {
  const size = 24 + ((i * 53) % 1200);
  if (data.length !== size) return `length ${data.length}, expected ${size}`;
  for (let j = 0; j < size; ++j) {
    const want = Number((BigInt(i) * 131n + BigInt(j) * 17n + ((BigInt(j) * BigInt(j)) >> 5n)) & 255n);
    if (data[j] !== want) return `byte ${j} is ${data[j]}, expected ${want}`;
  }
  return undefined;
}

const messages = expected.messages;
const count = expected.message_count;
const wantedLogTimes = messages.log_time.map(BigInt);
const wantedPublishTimes = messages.publish_time.map(BigInt);
const decompressHandlers = await loadDecompressHandlers();

function checkMessage(index, message, what) {
  if (index < 0 || index >= count) {
    failures.push(`${what}: unexpected message with sequence ${message.sequence}`);
    return;
  }
  same(message.channelId, messages.channel[index], `${what} ${index} channel`);
  same(message.logTime, wantedLogTimes[index], `${what} ${index} log time`);
  same(message.publishTime, wantedPublishTimes[index], `${what} ${index} publish time`);
  const payloadProblem = payloadMatches(index, message.data);
  check(payloadProblem === undefined, `${what} ${index} payload: ${payloadProblem}`);
}

// A reader that throws (a bad CRC, a malformed record) is a failure like any mismatch.
async function readWithReferenceReaders() {
  // Indexed reader.
  const handle = await open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
    same(reader.header.library, expected.library, "header library");
    same(reader.header.profile, expected.profile, "header profile");

    const stats = reader.statistics;
    check(stats !== undefined, "no Statistics record");
    if (stats) {
      same(stats.messageCount, BigInt(count), "statistics message count");
      same(stats.channelCount, expected.channels.length, "statistics channel count");
      same(stats.schemaCount, expected.channels.filter((c) => c.schema_id !== 0).length, "statistics schema count");
      same(stats.chunkCount, expected.chunk_count, "statistics chunk count");
      same(stats.messageStartTime, wantedLogTimes.reduce((a, b) => (b < a ? b : a)), "statistics start time");
      same(stats.messageEndTime, wantedLogTimes.reduce((a, b) => (b > a ? b : a)), "statistics end time");
      for (const channel of expected.channels) {
        same(stats.channelMessageCounts.get(channel.id), BigInt(channel.count), `statistics count of ${channel.topic}`);
      }
    }

    same(reader.channelsById.size, expected.channels.length, "channels in the summary");
    for (const channel of expected.channels) {
      const got = reader.channelsById.get(channel.id);
      check(got !== undefined, `channel ${channel.id} missing from the summary`);
      if (!got) continue;
      same(got.topic, channel.topic, `channel ${channel.id} topic`);
      same(got.messageEncoding, channel.message_encoding, `channel ${channel.id} message encoding`);
      same(got.schemaId, channel.schema_id, `channel ${channel.id} schema id`);
      for (const [key, value] of Object.entries(channel.metadata)) {
        same(got.metadata.get(key), value, `channel ${channel.id} metadata ${key}`);
      }
      if (channel.schema_id !== 0) {
        const schema = reader.schemasById.get(channel.schema_id);
        check(schema !== undefined, `schema ${channel.schema_id} missing from the summary`);
        if (schema) {
          same(schema.name, channel.schema_name, `schema ${channel.schema_id} name`);
          same(schema.encoding, channel.schema_encoding, `schema ${channel.schema_id} encoding`);
          same(new TextDecoder().decode(schema.data), channel.schema_data, `schema ${channel.schema_id} data`);
        }
      }
    }

    same(reader.chunkIndexes.length, expected.chunk_count, "chunk indexes");
    check(reader.chunkIndexes.length > 1, "the sample should span several chunks");
    let previousChunkEnd = 0n;
    for (const [i, index] of reader.chunkIndexes.entries()) {
      same(index.compression, expected.compression, `chunk ${i} compression`);
      check(index.chunkStartOffset > previousChunkEnd || i === 0, `chunk ${i} overlaps the previous one`);
      previousChunkEnd = index.chunkStartOffset + index.chunkLength;
      check(index.messageIndexOffsets.size > 0, `chunk ${i} has no message indexes`);
      if (expected.compression === "") same(index.compressedSize, index.uncompressedSize, `chunk ${i} sizes`);
    }
    same(reader.footer.summaryCrc !== 0, true, "footer carries a summary CRC");

    // The data section CRC: the indexed reader reports it but leaves checking it to us.
    const bytes = await readFile(file);
    same(BigInt(bytes.length), BigInt(expected.file_size), "file size");
    check(reader.dataSectionCrc !== undefined && reader.dataSectionCrc !== 0, "DataEnd carries no data section CRC");
    same(crc32(bytes.subarray(0, Number(reader.dataEndOffset))), reader.dataSectionCrc, "data section CRC");

    let read = 0;
    let previousLogTime = -1n;
    for await (const message of reader.readMessages({ validateCrcs: true })) {
      check(message.logTime >= previousLogTime, `indexed message ${read} out of log-time order`);
      previousLogTime = message.logTime;
      checkMessage(message.sequence, message, "indexed message");
      ++read;
      if (failures.length > 20) break;
    }
    same(read, count, "messages read by the indexed reader");
  } finally {
    await handle.close();
  }

  // Streaming reader over the whole file, in 64 KiB pieces.
  {
    const bytes = await readFile(file);
    const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
    const seen = new Map();
    let messagesSeen = 0;
    for (let offset = 0; offset < bytes.length; offset += 65536) {
      stream.append(bytes.subarray(offset, Math.min(bytes.length, offset + 65536)));
      for (let record; (record = stream.nextRecord()); ) {
        seen.set(record.type, (seen.get(record.type) ?? 0) + 1);
        if (record.type === "Message") {
          same(record.sequence, messagesSeen, "streamed message order");
          checkMessage(record.sequence, record, "streamed message");
          ++messagesSeen;
        }
      }
    }
    check(stream.done(), "the streaming reader did not reach a valid end of file");
    same(messagesSeen, count, "messages read by the streaming reader");
    for (const type of ["Header", "DataEnd", "Statistics", "Footer"]) same(seen.get(type), 1, `streamed ${type} records`);
    same(seen.get("ChunkIndex"), expected.chunk_count, "streamed ChunkIndex records");
    check((seen.get("MessageIndex") ?? 0) >= expected.chunk_count, "streamed MessageIndex records");
    console.log(`streamed records: ${[...seen].map(([type, n]) => `${type} ${n}`).join(", ")}`);
  }
}

try {
  await readWithReferenceReaders();
} catch (error) {
  failures.push(`@mcap/core refused the file: ${error.message}`);
}

if (failures.length > 0) {
  console.error(`${file}: ${failures.length} mismatch(es) with @mcap/core:`);
  for (const failure of failures.slice(0, 20)) console.error(`  ${failure}`);
  process.exit(1);
}
console.log(
  `${file}: @mcap/core indexed and streaming readers agree: ${count} messages, ${expected.chunk_count} chunks, compression "${expected.compression}"`,
);
